# HumanoidOcc, small CPU configuration (models.md 13.2 / 13.3): trains on 2 cores in minutes.
# 6 cameras at 240x192 (the quick dataset's image size), tiny ResNet + FPN (1 level at stride 16), PointPillars at 0.2 m,
# BEV 100 x 100 at 0.2 m, logits on the full 200 x 200 x 24 grid (the head upsamples; docs/MODELS.md),
# the LiDAR skip into the head, the sweep's voxels painted from the images, 2 past frames.
model: humanoidocc
seed: 0
network:
  modality: both                 # both | camera | lidar
  projection: distortion_aware   # distortion_aware | pinhole
  image_input: raw               # raw | undistorted (then projection: pinhole)
  past_frames: 2                 # 0..3 (T = past_frames + 1 frames)
  image_size: [240, 192]         # network input W, H (160 x 128: mIoU 27.8 instead of 30.8, results/runner/learning.md)
  output_stride: 1               # output voxel = dataset voxel: the full grid
  bev_stride: 2                  # BEV cell = 2 x dataset voxel (0.2 m)
  lidar_skip: occupancy          # the sweep voxelised on the output grid joins the head
  painting: {aux: 1.0, local_channels: 16, hidden: 64}   # the sweep's voxels classified from the images (docs/MODELS.md)
  image_backbone:
    block: basic
    layers: [1, 1, 1, 1]
    widths: [16, 32, 64, 128]
    stem_channels: 16
    stem_kernel: 3
    out_stages: [2, 3]           # C4, C5
  fpn: {out_channels: 64, num_outs: 1}
  pillars: {max_points: 16, max_pillars: 6000}
  pfn_channels: 32
  second: {channels: [32, 64, 128], layers: [1, 2, 2], strides: [1, 2, 2], up_strides: [1, 2, 4], up_channels: 32}
  query_channels: 64
  cross_attention:
    channels: 64
    heads: 4
    levels: 1
    points_per_anchor: 2
    z_anchors_m: [-1.2, -0.6, 0.0, 0.6]
    dropout: 0.1
  fused_channels: 64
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
# Training (hocc train; keys in docs/TRAINING.md). Sized for the quick home dataset (16 train clips
# x 24 frames): 2 epochs x 384 steps at ~1.05 s per step on 2 idle cores, about 13.5 minutes; the
# validation split scored every 192 steps (metrics.csv). Measured recipe: results/runner/learning.md
# (the report: lr 2e-4, 20 epochs, batch 4 on 8 GPUs, temporal fusion from the second epoch).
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
