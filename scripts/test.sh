#!/usr/bin/env bash
# The test command: set-up, build, and every test (ctest prints its summary; non-zero on failure);
# then the suites of the libraries without libtorch (core, data, metrics, render, gate, annotate,
# sim, rig, the experiment runner and the reader fuzzing, 30 s per reader) built again and run
# under AddressSanitizer + UBSan (CMakePresets.json "asan": build/asan).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh default
ctest --preset default -j "$(nproc)" --timeout 900
bash scripts/build.sh asan
ctest --preset asan -j "$(nproc)" --timeout 900
