#!/usr/bin/env bash
# The test command: set-up, build, and every test (ctest prints its summary; non-zero on failure).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh default
ctest --preset default -j "$(nproc)" --timeout 900
