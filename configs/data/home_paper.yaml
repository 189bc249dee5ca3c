# The report's dataset sizes: 180 train + 20 val clips of 200 frames, six 960 x 768 images.
# About 1 s per frame on 2 cores (see results/sim/): ~11 hours for the 40000 frames.
name: home_paper
scene_type: home
rig: rig/humanoid_head.yaml
classes: classes/home.yaml
grid: {range_m: [-10.0, -10.0, -1.5, 10.0, 10.0, 0.9], voxel_m: 0.1}
images: {scale: 1.0, format: jpg}
seed: 20250601
clips: {train: 180, val: 20, frames: 200}
scene:
  size_min_m: [10.0, 8.0]
  size_max_m: [16.0, 12.0]
  pedestrians: 4
  special_postures: 3
  robots: 1
  clutter: 1.2
walk: {max_speed_mps: 1.2, max_turn_rate_radps: 0.4, head_height_m: 1.45}
odometry: {scale_sigma: 0.01, yaw_bias_sigma_radpm: 0.003, trans_noise_m_per_sqrt_m: 0.01}
camera: {noise_sigma: 2.0, shadows: true}
lidar: {dropout_prob: 0.01, glass_return_prob: 0.12}
