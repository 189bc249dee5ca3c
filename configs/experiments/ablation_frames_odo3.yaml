# The frames ablation on the quick home data with the odometry error scaled by 3 (0: exact poses;
# configs/data/home_quick_odo3.yaml). With ablation_frames.yaml (scale 1) it tests the report's
# explanation of its temporal result: if accumulated pose error is why more than two frames hurt,
# the drop from two to four frames grows with the scale. About 60 min on 2 cores (dataset and
# 4 models of its own).
#   hocc run --config configs/experiments/ablation_frames_odo3.yaml
base: ablation_frames.yaml
name: ablation_frames_odo3
out_dir: out/quick_odo3
stages:
  simulate:
    config: configs/data/home_quick_odo3.yaml
