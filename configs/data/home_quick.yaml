# Quick home dataset: the embedded default of the main job (a minute or two on 2 cores).
# 16 train + 4 val clips of 24 frames (2.4 s at 10 Hz), six 240 x 192 images per frame: 16 homes to
# learn from rather than 4 (results/runner/learning.md), 96 validation frames in 4 homes.
name: home_quick
scene_type: home
rig: rig/humanoid_head.yaml          # relative to configs/
classes: classes/home.yaml
grid: {range_m: [-10.0, -10.0, -1.5, 10.0, 10.0, 0.9], voxel_m: 0.1}
images: {scale: 0.25, format: png}
seed: 20250601
clips: {train: 16, val: 4, frames: 24}
scene:
  size_min_m: [10.0, 8.0]
  size_max_m: [14.0, 11.0]
  pedestrians: 3
  special_postures: 3                # sitting, bending, carrying
  robots: 1
  clutter: 1.0
walk: {max_speed_mps: 1.2, max_turn_rate_radps: 0.4, head_height_m: 1.45, bob_m: 0.025,
       pitch_sway_deg: 1.5, roll_sway_deg: 1.0, clearance_m: 0.3}
odometry: {scale_sigma: 0.01, yaw_bias_sigma_radpm: 0.003, trans_noise_m_per_sqrt_m: 0.01,
           yaw_noise_rad_per_sqrt_m: 0.002, z_noise_m_per_sqrt_m: 0.003, tilt_noise_rad: 0.002}
camera: {noise_sigma: 2.0, shadows: true, exposure: 1.0, vignetting: 0.25}
lidar: {dropout_prob: 0.01, glass_return_prob: 0.12, intensity_noise: 0.03, dark_dropout: 0.25}
