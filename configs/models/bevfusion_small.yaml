# BEVFusion-style camera + LiDAR baseline, small CPU configuration (models.md 13.6 "Small", with the
# quick recipe's input and output): the tiny ResNet + FPN of humanoidocc_small (6 cameras at
# 240 x 192) lifted from its stride-8 level by a 1x1 depth / context head (28 distance bins along
# each ray + 32 context channels), LSS into a 200 x 200 BEV at 0.1 m brought to 0.2 m by BEVFusion's
# downsample block; the LiDAR as PointPillars' feature net only (32 channels at 0.2 m, as in
# BEVFusion-PointPillars); ConvFuser 64 -> 64; T = 2 frames; SECOND (64 at 100 x 100, 128 at 50 x 50)
# + SECONDFPN (64, 64) as the decoder; the channel-to-height head to the full 200 x 200 x 24 grid.
# Trained with the same recipe as humanoidocc_small so that the two compare.
model: bevfusion
seed: 0
network:
  modality: both                 # camera + LiDAR (the only choice)
  projection: distortion_aware   # distortion_aware | pinhole (rays of the feature pixels)
  past_frames: 1                 # 0..3 (current + 1 warped)
  image_size: [240, 192]         # network input W, H
  output_stride: 1               # output voxel = dataset voxel: the full grid
  bev_stride: 2                  # fused BEV cell = 2 x dataset voxel (0.2 m); the head upsamples
  camera_downsample: 2           # the LSS pools at 0.1 m, the downsample block strides 2
  image_backbone:
    block: basic
    layers: [1, 1, 1, 1]
    widths: [16, 32, 64, 128]
    stem_channels: 16
    stem_kernel: 3
    out_stages: [1, 2, 3]        # C3-C5: the FPN's first level (lifted) at stride 8
  fpn: {out_channels: 64, num_outs: 1}
  depth: {min_m: 0.3, max_m: 14.3, bins: 28, loss_weight: 0.0}   # metres along the ray; BEVFusion's
                                 # LSS has no depth supervision (the LiDAR branch carries the geometry)
  context_channels: 32
  pillars: {max_points: 16, max_pillars: 6000}
  pfn_channels: 32
  fused_channels: 64
  decoder: {channels: [64, 128], layers: [1, 1], strides: [1, 2], up_strides: [1, 2], up_channels: 64}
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
  epochs: 2
  warmup_steps: 30
  min_lr_ratio: 0.05
  grad_clip: 10.0
  batch_size: 1
  history_from_epoch: 1
  checkpoint_every: 100
  label_mask: camera
  eval_every: 192
  eval_frames_per_clip: 6        # 24 val frames per evaluation (about 14 s each)
  ema_decay: 0.99                # model.pt = the weights' moving average: seed spread (results/runner/learning.md, finding 15)
