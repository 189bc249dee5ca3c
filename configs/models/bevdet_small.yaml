# BEVDet4D-Depth-style camera-only baseline, small CPU configuration (models.md 13.4 "Small", with
# the quick recipe's input and output): the tiny ResNet + FPN of humanoidocc_small (6 cameras at
# 240 x 192) lifted from its stride-8 level, a 1x1 depth / context head (28 distance bins along each
# ray + 32 context channels) trained against LiDAR depth (BEVDepth; depth.loss_weight), LSS into a
# 100 x 100 BEV at 0.2 m with Z collapsed, T = 2 frames (64 channels), the BEV encoder and the
# channel-to-height head upsampling to the full 200 x 200 x 24 grid. Trained with the same
# recipe as humanoidocc_small so that the two compare. Measured: results/runner/learning.md,
# finding 14 (stride 16 at 160 x 128 with output stride 2 and no depth loss: finding 12).
model: bevdet
seed: 0
network:
  modality: camera               # camera only (the only choice)
  projection: distortion_aware   # distortion_aware | pinhole (rays of the feature pixels)
  past_frames: 1                 # 0..3 (BEVDet4D: current + 1 warped)
  image_size: [240, 192]         # network input W, H
  output_stride: 1               # output voxel = dataset voxel: the full grid
  bev_stride: 2                  # BEV cell = 2 x dataset voxel (0.2 m); the head upsamples
  image_backbone:
    block: basic
    layers: [1, 1, 1, 1]
    widths: [16, 32, 64, 128]
    stem_channels: 16
    stem_kernel: 3
    out_stages: [1, 2, 3]        # C3-C5: the FPN's first level (lifted) at stride 8
  fpn: {out_channels: 64, num_outs: 1}
  depth: {min_m: 0.3, max_m: 14.3, bins: 28, loss_weight: 1.0}   # metres along the ray (the grid's corners
                                 # are 14.1 m away); BEVDepth's depth BCE weight
  context_channels: 32
  bev_encoder: {channels: [32, 64, 128], blocks: [1, 1, 1], neck_mid: 128, out_channels: 64}
  head: {height_channels: 8, blocks3d: 1}
loss:
  focal: 1.0
  lovasz: 1.0
  sem_scal: 0.5                  # camera only: sem_scal's per-class recall terms spread occupancy over
  geo_scal: 4.0                  # free space and geo_scal's precision term holds it back (learning.md,
                                 # finding 17: geometric IoU 14.5 -> 21.6-22.0 % for BEVDet)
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
