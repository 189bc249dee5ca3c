# The quick home dataset with the odometry error scaled by 3 (walk.h OdometryParams: noise_scale):
# the same clips, walks and sensor data as home_quick.yaml, only the odometry poses that temporal
# fusion warps its history with differ. For the pose-error study of the frames ablation
# (configs/experiments/ablation_frames_odo3.yaml, docs/EXPERIMENTS.md).
base: home_quick.yaml
name: home_quick_odo3
odometry: {noise_scale: 3}
