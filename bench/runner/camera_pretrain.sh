#!/usr/bin/env bash
# A camera branch pretrained on more simulated homes, frozen under BEVDet small
# (results/runner/learning.md, finding 30): the image ResNet + FPN and the depth / context net of
# bevdet_small trained on configs/data/home_pretrain.yaml (64 other homes) with the depth and
# image-semantic losses alone (configs/models/bevdet_pretrain.yaml); then BEVDet small trained on
# the quick data with that branch copied and frozen (train.init_from, train.freeze), one seed per
# thread side by side; each scored on the val split against the `prior` reference and the same
# recipe trained from scratch (CONTROL=1; main_quick's bevdet_small row is its seed 0).
# Every step is skipped when its output exists, so an interrupted run continues where it stopped.
# Usage: bench/runner/camera_pretrain.sh [HOCC] [WORK_DIR] [SEEDS]
#        (defaults: build/default/bin/hocc, out/camera_pretrain, "0 1")
set -euo pipefail
cd "$(dirname "$0")/../.."
hocc=$(realpath "${1:-build/default/bin/hocc}")
work=${2:-out/camera_pretrain}
seeds=${3:-0 1}
mkdir -p "$work"
work=$(realpath "$work")
dataset() {  # dataset CONFIG DIR: simulated and annotated once
  [ -e "$2/.annotated" ] && return 0
  rm -rf "$2"
  "$hocc" simulate --config "$1" --out "$2" > "$2.simulate.log"
  "$hocc" annotate --data "$2" --poses gt > "$2.annotate.log"
  touch "$2/.annotated"
}
train() {  # train CONFIG DATA RUN THREADS: resumed when a checkpoint exists
  [ -e "$3/.trained" ] && return 0
  local resume=""
  [ -e "$3/checkpoint.pt" ] && resume=--resume
  HOCC_THREADS=$4 "$hocc" train --config "$1" --data "$2" --out "$3" $resume > "$3.train.log" 2>&1
  touch "$3/.trained"
}
score() {  # score RUN: val predictions and their result
  [ -e "$1.result.json" ] && return 0
  rm -rf "$1.pred"
  "$hocc" predict --run "$1" --data "$work/quick" --split val --out "$1.pred" > "$1.predict.log" 2>&1
  "$hocc" eval --gt "$work/quick" --pred "$1.pred" --split val --preset humanoid --out "$1.result.json" > /dev/null
}
dataset configs/data/home_pretrain.yaml "$work/pretrain_data"
train configs/models/bevdet_pretrain.yaml "$work/pretrain_data" "$work/pretrain_run" 2
dataset configs/data/home_quick.yaml "$work/quick"
train configs/models/prior.yaml "$work/quick" "$work/prior" 1
score "$work/prior"
pids=()
for s in $seeds; do
  cfg=$work/bevdet_pretrained_s$s.yaml
  printf 'base: %s\nseed: %s\ntrain:\n  init_from: %s\n  freeze: [image_backbone, image_neck, depth_net]\n  init_blocks: [image_backbone, image_neck, depth_net]\n' \
    "$PWD/configs/models/bevdet_small.yaml" "$s" "$work/pretrain_run" > "$cfg"
  train "$cfg" "$work/quick" "$work/bevdet_pretrained_s$s" 1 &
  pids+=($!)
  if [ "${CONTROL:-0}" = 1 ]; then
    printf 'base: %s\nseed: %s\n' "$PWD/configs/models/bevdet_small.yaml" "$s" > "$work/bevdet_scratch_s$s.yaml"
    train "$work/bevdet_scratch_s$s.yaml" "$work/quick" "$work/bevdet_scratch_s$s" 1 &
    pids+=($!)
  fi
done
for p in "${pids[@]}"; do wait "$p"; done
results=()
for s in $seeds; do
  score "$work/bevdet_pretrained_s$s"
  results+=("$work/bevdet_pretrained_s$s.result.json")
  if [ "${CONTROL:-0}" = 1 ]; then score "$work/bevdet_scratch_s$s"; fi
done
{
  echo "**BEVDet small with a pretrained, frozen camera branch** (val, humanoid preset, %):"
  echo
  echo "| run | mIoU | RayIoU | geometric IoU |"
  echo "|---|---:|---:|---:|"
  for r in "$work"/prior.result.json "$work"/bevdet_*_s*.result.json; do
    python3 -c 'import json, sys; r = json.load(open(sys.argv[1])); print("| %s | %.2f | %.2f | %.2f |" % (sys.argv[2], 100 * r["mIoU"], 100 * r["RayIoU"], 100 * r["geometric_IoU"]))' \
      "$r" "$(basename "$r" .result.json)"
  done
  echo
  echo "\`hocc compare\`, the pretrained seeds pooled against \`prior\`:"
  echo
  echo '```'
  "$hocc" compare "$work/prior.result.json" "$(IFS=,; echo "${results[*]}")" --name-a prior --name-b bevdet_pretrained
  echo '```'
} > "$work/camera_pretrain.md"
echo "$work/camera_pretrain.md"
