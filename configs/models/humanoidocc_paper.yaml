# HumanoidOcc, paper configuration (models.md 13.3): ResNet-50 + FPN (C4, C5 -> 256, 2 levels),
# 6 x 960 x 768 images, PointPillars at 0.1 m, BEV 200 x 200, logits 200 x 200 x 24, 3 past frames
# (T = 4). 40.70 M parameters at 14 classes (the report: 40.5 M); inference only on CPU.
model: humanoidocc
seed: 0
network:
  modality: both
  projection: distortion_aware
  image_input: raw
  past_frames: 3
  image_size: [960, 768]
  output_stride: 1
  image_backbone: {depth: 50, out_stages: [2, 3]}
  fpn: {out_channels: 256, num_outs: 2}
  pillars: {max_points: 32, max_pillars: 30000}
  pfn_channels: 64
  second: {channels: [64, 128, 256], layers: [3, 5, 5], strides: [1, 2, 2], up_strides: [1, 2, 4], up_channels: 128}
  query_channels: 128
  cross_attention:
    channels: 128
    heads: 8
    levels: 2
    points_per_anchor: 2
    z_anchors_m: [-1.2, -0.6, 0.0, 0.6]
    dropout: 0.1
  fused_channels: 64
  bev_encoder: {channels: [64, 128, 256], blocks: [2, 2, 2], neck_mid: 512, out_channels: 256}
  head: {height_channels: 32, blocks3d: 1}
loss:
  focal: 1.0
  lovasz: 1.0
  sem_scal: 1.0
  geo_scal: 1.0
# Training (hocc train; keys in docs/TRAINING.md): the report's recipe (AdamW lr 2e-4, cosine with
# warm-up, 20 epochs, temporal fusion from the second epoch; the report's batch 4 ran on 8 GPUs).
train:
  lr: 2.0e-4
  weight_decay: 0.01
  epochs: 20
  warmup_steps: 500
  grad_clip: 35.0
  batch_size: 1
  history_from_epoch: 2
  checkpoint_every: 500
