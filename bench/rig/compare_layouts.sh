#!/usr/bin/env bash
# The layout comparison of results/rig/ (docs/RIG.md): five rigs over a flat floor in every pose,
# then the head and the chest rig inside a simulated home, with `hocc rig-coverage`; copies the
# tables, the figures' JSON and the images the docs show into results/rig/.
# Usage: bench/rig/compare_layouts.sh [HOCC] [WORK_DIR]   (defaults: build/default/bin/hocc, a temp dir)
set -euo pipefail
cd "$(dirname "$0")/../.."
hocc=${1:-build/default/bin/hocc}
work=${2:-$(mktemp -d)}
r=configs/rig
"$hocc" rig-coverage --force --out "$work/flat" --rig $r/humanoid_head.yaml --rig $r/humanoid_head_pitched.yaml \
  --rig $r/humanoid_head_4cam.yaml --rig $r/humanoid_head_lidar_tilt.yaml --rig $r/humanoid_chest.yaml
"$hocc" rig-coverage --force --out "$work/home" --rig $r/humanoid_head.yaml --rig $r/humanoid_chest.yaml \
  --scene configs/data/home_quick.yaml --clip 1 --frame 10 --poses walk,carry
out=results/rig
mkdir -p $out/img
for w in flat home; do
  cp "$work/$w/coverage.json" "$out/${w}_coverage.json"
  for f in coverage overlaps; do cp "$work/$w/tables/rig_$f.md" "$out/${w}_$f.md"; done
done
for f in humanoid_head/carry_floor humanoid_chest/carry_floor humanoid_head/footprints \
         humanoid_head_pitched/footprints humanoid_chest/carry_topview humanoid_head_lidar_tilt/walk_floor; do
  cp "$work/flat/$f.png" "$out/img/${f//\//_}.png"
done
echo "$out"
