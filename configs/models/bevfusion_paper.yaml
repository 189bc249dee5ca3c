# BEVFusion-style camera + LiDAR baseline, paper configuration (models.md 13.6): ResNet-50 with an
# FPN over C3-C5 -> 256 at stride 8 (96 x 120), a DepthLSS-style depth net (2 x Conv3x3 256, then
# 1x1 -> 56 distance bins + 80 context channels), LSS at 0.05 m (400 x 400) brought to 0.1 m by
# the downsample block; the full PointPillars branch of humanoidocc_paper (SECOND + SECONDFPN ->
# 384); ConvFuser 464 -> 256; the calibrated SECOND decoder (256 at 200 x 200 and 512 at 100 x 100,
# a strided conv + 6 per stage) + SECONDFPN (512, 512) -> 1024; the channel-to-height head.
# 60.04 M parameters at 14 classes (hocc model-info; the report: 60.6 M, -0.9 %: the image neck is
# the mmdet FPN, 0.65 M smaller than GeneralizedLSSFPN). Inference only on CPU.
model: bevfusion
seed: 0
network:
  modality: both
  projection: distortion_aware
  past_frames: 0
  image_size: [960, 768]
  output_stride: 1
  bev_stride: 1
  camera_downsample: 2
  image_backbone: {depth: 50, out_stages: [1, 2, 3]}
  fpn: {out_channels: 256, num_outs: 1}
  depth_encoder: {channels: 256, convs: 2}
  depth: {min_m: 0.5, max_m: 14.5, bins: 56, loss_weight: 0.0}
  context_channels: 80
  pillars: {max_points: 32, max_pillars: 30000}
  pfn_channels: 64
  lidar_backbone: {channels: [64, 128, 256], layers: [3, 5, 5], strides: [1, 2, 2], up_strides: [1, 2, 4], up_channels: 128}
  fused_channels: 256
  decoder: {channels: [256, 512], layers: [6, 6], strides: [1, 2], up_strides: [1, 2], up_channels: 512}
  head: {height_channels: 32, blocks3d: 1}
loss:
  focal: 1.0
  lovasz: 1.0
  sem_scal: 1.0
  geo_scal: 1.0
train:
  lr: 2.0e-4
  weight_decay: 0.01
  epochs: 20
  warmup_steps: 500
  grad_clip: 35.0
  batch_size: 1
  history_from_epoch: 2
  checkpoint_every: 500
