# The report's main table on the quick profile: HumanoidOcc small against the three baselines
# (BEVDet4D-Depth-, FB-OCC- and BEVFusion-style small), each with 1 and 2 frames like the report's
# table, and the two non-learned references; the same data, recipe and
# evaluation. Shares out/quick with the main job, so the dataset and the HumanoidOcc run are
# reused from it.
#   hocc run --config configs/experiments/main_quick.yaml
# Seed spread of HumanoidOcc small: about 0.4 pp of mIoU and 0.5 pp of RayIoU (sd over 3 seeds,
# results/runner/learning.md); smaller differences between rows are not differences.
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
    - name: humanoidocc_small_f1
      config: configs/models/humanoidocc_small.yaml
      override: {network: {past_frames: 0}}
    - name: bevdet_small
      config: configs/models/bevdet_small.yaml
    - name: bevdet_small_f1
      config: configs/models/bevdet_small.yaml
      override: {network: {past_frames: 0}}
    - name: fbocc_small
      config: configs/models/fbocc_small.yaml
    - name: fbocc_small_f1
      config: configs/models/fbocc_small.yaml
      override: {network: {past_frames: 0}}
    - name: bevfusion_small
      config: configs/models/bevfusion_small.yaml
    - name: bevfusion_small_f1
      config: configs/models/bevfusion_small.yaml
      override: {network: {past_frames: 0}}
    - name: prior
      config: configs/models/prior.yaml
    - name: lidar_sweep
      config: configs/models/lidar_sweep.yaml
  predict:
    split: val
  eval:
    preset: humanoid
  report: {}
