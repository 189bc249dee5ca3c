# BEVDet4D-style camera-only baseline, small CPU configuration (models.md 13.4 "Small"): the same
# tiny ResNet + FPN as humanoidocc_small (6 cameras at 160x128, one level at stride 16), a 1x1
# depth / context head (28 distance bins along each ray + 32 context channels), LSS into a
# 100 x 100 BEV at 0.2 m with Z collapsed, T = 2 frames (64 channels), the BEV encoder and the
# channel-to-height head of HumanoidOcc small. Trained with the same recipe as humanoidocc_small
# so that the two compare. No depth supervision in this version (baselines/bevdet.h).
model: bevdet
seed: 0
network:
  modality: camera               # camera only (the only choice)
  projection: distortion_aware   # distortion_aware | pinhole (rays of the feature pixels)
  past_frames: 1                 # 0..3 (BEVDet4D: current + 1 warped)
  image_size: [160, 128]         # network input W, H
  output_stride: 2               # BEV cell / output voxel = 2 x dataset voxel
  image_backbone:
    block: basic
    layers: [1, 1, 1, 1]
    widths: [16, 32, 64, 128]
    stem_channels: 16
    stem_kernel: 3
    out_stages: [2, 3]           # C4, C5
  fpn: {out_channels: 64, num_outs: 1}
  depth: {min_m: 0.3, max_m: 14.3, bins: 28}   # metres along the ray: the grid's corners are 14.1 m away
  context_channels: 32
  bev_encoder: {channels: [32, 64, 128], blocks: [1, 1, 1], neck_mid: 128, out_channels: 64}
  head: {height_channels: 8, blocks3d: 1}
loss:
  focal: 1.0
  lovasz: 1.0
  sem_scal: 1.0
  geo_scal: 1.0
  focal_alpha: 0.25
  focal_gamma: 2.0
  sem_scal_include_empty: false
train:
  lr: 2.0e-3
  weight_decay: 0.01
  epochs: 3
  warmup_steps: 30
  min_lr_ratio: 0.05
  grad_clip: 10.0
  batch_size: 1
  history_from_epoch: 2
  checkpoint_every: 100
  label_mask: camera
