# FB-OCC-style camera-only baseline, paper configuration (models.md 13.5): ResNet-50 + FPN over
# C4-C5 -> 256 at stride 16 (48 x 60); BEVDepth's camera-aware depth net (CM_DepthNet: mid 512,
# 3 BasicBlocks, ASPP 512, no DCN; 56 distance bins + 80 context channels);
# LSS into a 100 x 100 x 12 volume at 0.2 m; the backward projection (100 x 100 queries, 8 heads,
# 4 Z anchors x 2 points, FFN 320); 3 past voxel frames (the reference: 16, with a time channel);
# ResNet3D 80/160/320 (2 blocks) -> FPN3D 304 -> the head (deblock to 152 @ 200 x 200 x 24): the
# report's calibration of the voxel widths (official 64/128/256, FPN3D 256: 68.45 M).
# 76,423,992 parameters at 14 classes, 3040 GFLOPs per frame (hocc model-info; the report: 76.8 M,
# -0.5 %; its module table sums to 76.51 M, 3086 GFLOPs). Inference only on CPU.
model: fbocc
seed: 0
network:
  modality: camera
  projection: distortion_aware
  past_frames: 3
  image_size: [960, 768]
  output_stride: 1
  voxel_stride: 2
  image_backbone: {depth: 50, out_stages: [2, 3]}
  fpn: {out_channels: 256, num_outs: 1}
  depth_net: {type: cm, mid_channels: 512, blocks: 3, aspp: true, aspp_mid_channels: 512}
  depth: {min_m: 0.5, max_m: 14.5, bins: 56, loss_weight: 1.0}
  context_channels: 80
  backward_projection: {heads: 8, points_per_anchor: 2, self_points: 4, ffn_channels: 320}
  voxel_encoder: {channels: [80, 160, 320], strides: [1, 2, 2], blocks: 2, fpn_channels: 304}
  head: {channels: 152}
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
