# The camera branch of bevdet_small.yaml (image ResNet + FPN, depth / context net) pretrained on
# configs/data/home_pretrain.yaml with its own losses alone: BEVDepth's depth loss against the
# LiDAR and the point-label cross-entropy of the lifted context (image_semantic_aux), every
# occupancy loss weight 0, one frame, one epoch (1536 steps, about 25 minutes on 2 cores). Its
# run starts the camera models through train.init_from with the branch frozen (train.freeze);
# what it gives: results/runner/learning.md, finding 30 (bench/runner/camera_pretrain.sh).
base: bevdet_small.yaml
network:
  past_frames: 0
  image_semantic_aux: 1.0
loss: {focal: 0.0, lovasz: 0.0, sem_scal: 0.0, geo_scal: 0.0}
train: {epochs: 1, eval_every: 0}
