# BEVDet4D-Depth-style camera-only baseline, paper configuration (models.md 13.4): ResNet-50 + FPN
# over C4-C5 -> 256 at stride 16 (48 x 60); BEVDepth's camera-aware depth net (CM_DepthNet: mid
# 512, 3 BasicBlocks, ASPP 512, no DCN; 56 distance bins + 64 context channels) trained against
# LiDAR depth; LSS into a 200 x 200 BEV at 0.1 m with Z collapsed; T = 2 frames (128 channels);
# CustomResNet 128 -> 144/288/576 (2 blocks each; the report's calibration of the official
# 128/256/512) + FPN_LSS (144 + 576 = 720 -> 512 -> 256); the channel-to-height head of
# humanoidocc_paper. 75,367,020 parameters at 14 classes, 2042 GFLOPs per frame (hocc model-info;
# the report: 75.37 M, -0.004 %, and 2042 GFLOPs). Inference only on CPU.
model: bevdet
seed: 0
network:
  modality: camera
  projection: distortion_aware
  past_frames: 1
  image_size: [960, 768]
  output_stride: 1
  bev_stride: 1
  image_backbone: {depth: 50, out_stages: [2, 3]}
  fpn: {out_channels: 256, num_outs: 1}
  depth_net: {type: cm, mid_channels: 512, blocks: 3, aspp: true, aspp_mid_channels: 512}
  depth: {min_m: 0.5, max_m: 14.5, bins: 56, loss_weight: 1.0}
  context_channels: 64
  bev_encoder: {channels: [144, 288, 576], blocks: [2, 2, 2], neck_mid: 512, out_channels: 256}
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
