# Pretraining set for the camera branches (results/runner/learning.md, finding 30): home_quick's
# scenes, walks and sensors in 64 other homes (a seed of its own, so none of home_quick's train or
# val homes), 24 frames each; one val clip only because a dataset has one. About 10 minutes to
# simulate and annotate on 2 cores.
base: home_quick.yaml
name: home_pretrain
seed: 20251221
clips: {train: 64, val: 1, frames: 24}
