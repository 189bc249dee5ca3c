#!/usr/bin/env bash
# What a sensor layout costs in accuracy (results/rig/layout_accuracy.md, docs/RIG.md): the same
# scenes, walks and body (configs/data/layout_{head,chest}.yaml: home_quick with the robot's body
# in view, carrying a box) simulated with the head rig and with the chest rig, HumanoidOcc small
# trained on each (one thread each, side by side), and each model scored against its own ground
# truth and against both layouts' ground truths, by distance band. Every step is skipped when its
# output exists, so an interrupted run continues where it stopped.
# Usage: bench/rig/layout_accuracy.sh [HOCC] [WORK_DIR]   (defaults: build/default/bin/hocc, out/layout)
set -euo pipefail
cd "$(dirname "$0")/../.."
hocc=$(realpath "${1:-build/default/bin/hocc}")
work=${2:-out/layout}
model=configs/models/humanoidocc_small.yaml
mkdir -p "$work"
for l in head chest; do
  d=$work/data_$l
  [ -e "$d/.annotated" ] && continue
  rm -rf "$d"
  "$hocc" simulate --config configs/data/layout_$l.yaml --out "$d" > "$work/simulate_$l.log"
  "$hocc" annotate --data "$d" --poses gt > "$work/annotate_$l.log"
  touch "$d/.annotated"
done
train() {  # train L: one thread, resumed when a checkpoint exists
  local run=$work/run_$1
  [ -e "$run/model.pt" ] && [ -e "$run/.trained" ] && return 0
  local resume=""
  [ -e "$run/checkpoint.pt" ] && resume=--resume
  HOCC_THREADS=1 "$hocc" train --config $model --data "$work/data_$1" --out "$run" $resume > "$work/train_$1.log" 2>&1
  touch "$run/.trained"
}
train head & h=$!
train chest & c=$!
wait $h
wait $c
for l in head chest; do
  [ -e "$work/pred_$l/.done" ] && continue
  rm -rf "$work/pred_$l"
  "$hocc" predict --run "$work/run_$l" --data "$work/data_$l" --split val --out "$work/pred_$l" > "$work/predict_$l.log"
  touch "$work/pred_$l/.done"
done
for m in head chest; do
  for g in head chest; do
    r=$work/result_${m}_on_$g.json
    [ -e "$r" ] || "$hocc" eval --gt "$work/data_$g" --pred "$work/pred_$m" --split val --preset humanoid --out "$r" \
      > /dev/null
  done
done
python3 - "$work" > "$work/layout_accuracy.md" <<'PY'
import json, sys
work = sys.argv[1]
bands = ["0-2m", "2-5m", "5-10m"]
def pct(x):
    return "-" if x is None else f"{100 * x:.2f}"
rows = []
for g in ("head", "chest"):
    for m in ("head", "chest"):
        r = json.load(open(f"{work}/result_{m}_on_{g}.json"))
        lo, hi = r["ci95"]["mIoU"] if "mIoU" in r.get("ci95", {}) else (None, None)
        cells = [f"{g} rig's", m, pct(r["mIoU"]), f"{pct(lo)}-{pct(hi)}" if lo is not None else "-",
                 pct(r["RayIoU"]), pct(r["geometric_IoU"])]
        for b in bands:
            br = r["bands"][b]
            cells += [pct(br["mIoU"]), pct(br["geometric_IoU"])]
        rows.append(cells)
head = ["ground truth", "trained on (rig)", "mIoU", "mIoU 95% CI", "RayIoU", "geometric IoU"]
for b in bands:
    head += [f"mIoU {b}", f"geo IoU {b}"]
print("**What a layout costs in accuracy** HumanoidOcc small (configs/models/humanoidocc_small.yaml, one "
      "thread) trained and evaluated (val, humanoid preset, IoU in %) on data simulated with the head "
      "and with the chest rig from the same scenes, walks and body (carrying a box); each model scored "
      "against both rigs' ground truths. Bands: horizontal distance from the ego origin.\n")
print("| " + " | ".join(head) + " |")
print("| " + " | ".join(["---"] * 2 + ["---:"] * (len(head) - 2)) + " |")
for c in rows:
    print("| " + " | ".join(c) + " |")
PY
# The chest-trained model against the head-trained one on each ground truth, paired over the clips.
for g in head chest; do
  echo
  echo "**On the $g rig's ground truth**, \`hocc compare\` (chest-trained minus head-trained):"
  echo
  echo '```'
  "$hocc" compare "$work/result_head_on_$g.json" "$work/result_chest_on_$g.json" --name-a head --name-b chest
  echo '```'
done >> "$work/layout_accuracy.md"
# How complete each rig's annotation is: occupied voxels of the val frames, and their overlap.
python3 - "$work" >> "$work/layout_accuracy.md" <<'PY'
import os, sys
import numpy as np
work = sys.argv[1]
n = {"head": 0, "chest": 0, "both": 0, "head_in_chest_mask": 0, "chest_in_chest_mask": 0, "mask_head": 0, "mask_chest": 0}
for clip in sorted(os.listdir(f"{work}/data_head")):
    if not clip.startswith("val"):
        continue
    for f in sorted(x for x in os.listdir(f"{work}/data_head/{clip}") if x.isdigit()):
        h = np.load(f"{work}/data_head/{clip}/{f}/labels.npz")
        c = np.load(f"{work}/data_chest/{clip}/{f}/labels.npz")
        ho = (h["semantics"] != 0) & (h["semantics"] != 255)
        co = (c["semantics"] != 0) & (c["semantics"] != 255)
        n["head"] += int(ho.sum()); n["chest"] += int(co.sum()); n["both"] += int((ho & co).sum())
        n["head_in_chest_mask"] += int((ho & c["mask_camera"]).sum())
        n["chest_in_chest_mask"] += int((co & c["mask_camera"]).sum())
        n["mask_head"] += int(h["mask_camera"].sum()); n["mask_chest"] += int(c["mask_camera"].sum())
print("\n**How complete each rig's annotation is** (voxels summed over the val frames):\n")
print("| | head rig | chest rig |\n| --- | ---: | ---: |")
print(f"| occupied voxels | {n['head']} | {n['chest']} ({100 * n['chest'] / n['head']:.1f} %) |")
print(f"| of them occupied in the other rig's annotation | {100 * n['both'] / n['head']:.1f} % | {100 * n['both'] / n['chest']:.1f} % |")
print(f"| voxels in the camera mask | {n['mask_head']} | {n['mask_chest']} |")
print(f"| occupied in the head annotation, inside the chest's camera mask | | {n['head_in_chest_mask']} (chest annotation: {n['chest_in_chest_mask']}) |")
PY
echo "$work/layout_accuracy.md"
