# The report's main table on the quick profile: HumanoidOcc small against the three baselines
# (BEVDet4D-Depth-, FB-OCC- and BEVFusion-style small), each with 1 and 2 frames like the report's
# table, and the two non-learned references; the same data, recipe and
# evaluation. Shares out/quick with the main job, so the dataset and the HumanoidOcc run are
# reused from it.
#   hocc run --config configs/experiments/main_quick.yaml
# The camera-only baselines (BEVDet, FB-OCC) start from a camera branch (image ResNet + FPN, depth
# / context net) pretrained on 64 other simulated homes and kept frozen: trained from scratch on the
# quick data they do not get above `prior` (results/runner/learning.md, findings 17-30). Like the
# report's ImageNet-pretrained backbones, it is a start HumanoidOcc small does not get (its image
# backbone is its own), so it can only narrow HumanoidOcc's lead.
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
  pretrain:
    - name: camera
      data: configs/data/home_pretrain.yaml
      config: configs/models/bevdet_pretrain.yaml
      blocks: [image_backbone, image_neck, depth_net]
      freeze: true
  models:
    - name: humanoidocc_small
      config: configs/models/humanoidocc_small.yaml
    - name: humanoidocc_small_f1
      config: configs/models/humanoidocc_small.yaml
      override: {network: {past_frames: 0}}
    - name: bevdet_small
      config: configs/models/bevdet_small.yaml
      init_from: camera
    - name: bevdet_small_f1
      config: configs/models/bevdet_small.yaml
      init_from: camera
      override: {network: {past_frames: 0}}
    - name: fbocc_small
      config: configs/models/fbocc_small.yaml
      init_from: camera
    - name: fbocc_small_f1
      config: configs/models/fbocc_small.yaml
      init_from: camera
      override: {network: {past_frames: 0}}
    - name: bevfusion_small
      config: configs/models/bevfusion_small.yaml
    - name: bevfusion_small_f1
      config: configs/models/bevfusion_small.yaml
      override: {network: {past_frames: 0}}
    - name: prior
      config: configs/models/prior.yaml
      seeds: [0]                 # non-learned: one seed whatever the experiment's `seeds:`
    - name: lidar_sweep
      config: configs/models/lidar_sweep.yaml
      seeds: [0]
  predict:
    split: val
  eval:
    preset: humanoid
  report: {}
# The report's claims about this table, checked in the report's Findings section (docs/REPORT.md):
# `better` above `worse` on each metric, resolved by the paired interval over the val clips or not.
findings:
  - {claim: HumanoidOcc has the best RayIoU (2 frames), better: humanoidocc_small, worse: bevdet_small,
     metrics: [mIoU, RayIoU], report: 55.73 / 61.32 against 47.95 / 55.00}
  - {claim: HumanoidOcc has the best RayIoU (2 frames), better: humanoidocc_small, worse: fbocc_small,
     metrics: [mIoU, RayIoU], report: 55.73 / 61.32 against 46.70 / 58.45}
  - {claim: HumanoidOcc has the best RayIoU (2 frames), better: humanoidocc_small, worse: bevfusion_small,
     metrics: [mIoU, RayIoU], report: 55.73 / 61.32 against 53.21 / 59.56}
  - {claim: HumanoidOcc has the best RayIoU (1 frame), better: humanoidocc_small_f1, worse: bevdet_small_f1,
     metrics: [RayIoU], report: 60.49 against 59.13}
  - {claim: HumanoidOcc has the best RayIoU (1 frame), better: humanoidocc_small_f1, worse: fbocc_small_f1,
     metrics: [RayIoU], report: 60.49 against 59.10}
  - {claim: HumanoidOcc has the best RayIoU (1 frame), better: humanoidocc_small_f1, worse: bevfusion_small_f1,
     metrics: [RayIoU], report: 60.49 against 60.24}
  - {claim: BEVFusion has the best mIoU with 1 frame, better: bevfusion_small_f1, worse: humanoidocc_small_f1,
     metrics: [mIoU], report: 53.98 against 52.79}
