# FB-OCC-style camera-only baseline, small CPU configuration (models.md 13.5 "Small", with the
# quick recipe's input and output): the camera branch of bevdet_small (tiny ResNet + FPN lifted from
# its stride-8 level, a 1x1 depth / context head: 28 distance bins along each ray + 32 context
# channels, trained against LiDAR depth) pooled into a 50 x 50 x 6 volume at 0.4 m (Z kept); the
# depth-aware backward projection (50 x 50 BEV queries, 4 heads, 4 Z anchors x 2 points) re-added to
# every slab; T = 2 voxel frames; ResNet3D 32/64/128 -> FPN3D 64 -> the FB-OCC head (deblock to
# 100 x 100 x 12, logits upsampled to the full 200 x 200 x 24 grid). Trained with the same recipe
# as bevdet_small so that the two compare.
model: fbocc
seed: 0
network:
  modality: camera               # camera only (the only choice)
  projection: distortion_aware   # distortion_aware | pinhole (rays of the feature pixels)
  past_frames: 1                 # 0..3 past voxel volumes, warped in the plane: T = 2 as the
                                 # report's main table (models.md's small T = 3 is past_frames: 2)
  image_size: [240, 192]         # network input W, H
  output_stride: 1               # output voxel = dataset voxel: the full grid
  voxel_stride: 4                # volume voxel = 4 x dataset voxel (0.4 m): 50 x 50 x 6
  image_backbone:
    block: basic
    layers: [1, 1, 1, 1]
    widths: [16, 32, 64, 128]
    stem_channels: 16
    stem_kernel: 3
    out_stages: [1, 2, 3]        # C3-C5: the FPN's first level (lifted) at stride 8
  fpn: {out_channels: 64, num_outs: 1}
  depth: {min_m: 0.3, max_m: 14.3, bins: 28, loss_weight: 1.0}   # metres along the ray; FB-OCC's depth
                                 # BCE weight 1.0
  context_channels: 32           # C: the volume's and the BEV queries' width
  backward_projection: {heads: 4, points_per_anchor: 2, self_points: 4}   # anchors: 4 slab centres
                                 # of the grid's height (-1.2, -0.6, 0, 0.6 m); FFN 4 C
  voxel_encoder: {channels: [32, 64, 128], strides: [1, 2, 2], blocks: 1, fpn_channels: 64}
  head: {channels: 32}           # deblock width C' (predictor hidden C' / 2)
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
  eval_frames_per_clip: 6        # 24 val frames per evaluation
  ema_decay: 0.99                # model.pt = the weights' moving average (as bevdet_small)
