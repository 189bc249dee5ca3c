# The report's main table on the quick profile: HumanoidOcc small against the baselines built so
# far (BEVDet4D-style small), the same data, recipe and evaluation. Shares out/quick with the main
# job, so the dataset and the HumanoidOcc run are reused from it.
#   hocc run --config configs/experiments/main_quick.yaml
# The quick models' training is chaotic under float rounding (docs/GATES.md): differences of a
# few points between rows are within what rounding alone gives.
name: main_quick
out_dir: out/quick
stages:
  simulate:
    config: configs/data/home_quick.yaml
  annotate:
    poses: gt
    fidelity: true
    fidelity_stride: 24
  models:
    - name: humanoidocc_small
      config: configs/models/humanoidocc_small.yaml
    - name: bevdet_small
      config: configs/models/bevdet_small.yaml
  predict:
    split: val
  eval:
    preset: humanoid
  report: {}
