# The main job on the embedded default: simulated home data (quick profile), ground truth,
# HumanoidOcc small, evaluation with the humanoid preset, the regression gate against the committed
# baseline (a sanity gate: docs/GATES.md), HTML report.
# `hocc run --config configs/experiments/quick.yaml` runs every stage in order; each stage's output
# is cached under out_dir by a hash of its inputs, so a second run reuses what is done.
name: quick
out_dir: out/quick
stages:
  simulate:
    config: configs/data/home_quick.yaml
  annotate:
    poses: gt
    fidelity: true                 # compare with the simulator's true surfaces
    fidelity_stride: 24            # on every 24th frame (about 1.5 s per compared frame; 20 frames)
  train:
    config: configs/models/humanoidocc_small.yaml
  predict:
    split: val
  eval:
    preset: humanoid
  gate:
    config: configs/gates/quick.yaml
    baseline: results/baselines/quick.json
  report: {}
