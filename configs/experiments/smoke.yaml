# Every stage of the main job on a tiny dataset and a few training steps: the integration test
# (tests/eval) and a quick check that a build works end to end. Numbers from it mean nothing.
name: smoke
out_dir: out/smoke
stages:
  simulate:
    config: configs/data/home_smoke.yaml
  annotate:
    poses: gt
    fidelity: true
    fidelity_stride: 4
  train:
    config: configs/models/humanoidocc_small.yaml
    max_steps: 3
  predict:
    split: val
  eval:
    preset: humanoid
  report: {}
