# Non-learned reference (baselines/references.h): the majority label of each voxel position over
# the train split, whatever the input. A learned model below this row has learned nothing.
model: prior
seed: 0
network: {}
train:
  label_mask: camera
