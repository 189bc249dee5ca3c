#!/usr/bin/env bash
# The main job on the embedded default (simulated home data, quick profile): set-up, build, then
# `hocc run` of configs/experiments/quick.yaml. Stages are cached under out/quick by config hash,
# so a second run reuses what is done. The last line printed is the path of the HTML report.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh default
exec ./build/default/bin/hocc run --config configs/experiments/quick.yaml "$@"
