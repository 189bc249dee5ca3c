# Non-learned reference (baselines/references.h): the current LiDAR sweep voxelised on the dataset
# grid, each hit voxel labelled with its z layer's majority occupied class over the train split.
# A model given the sweep should reconstruct geometry at least this well.
model: lidar_sweep
seed: 0
network: {}
train:
  label_mask: camera
