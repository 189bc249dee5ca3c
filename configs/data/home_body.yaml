# Home dataset with the robot's own body in view (data/sim/ego_body.h, docs/SIMULATOR.md "The
# robot's own body"): torso, shoulders and swinging upper arms below the head rig, carrying a box.
# LiDAR returns from the body carry point label 254 and every frame has a self-mask per camera
# (docs/FORMAT.md); the annotation leaves both out of the ground truth. Small: 2 train + 1 val
# clips of 12 frames, six 240 x 192 images per frame.
name: home_body
scene_type: home
rig: rig/humanoid_head.yaml          # relative to configs/
classes: classes/home.yaml
grid: {range_m: [-10.0, -10.0, -1.5, 10.0, 10.0, 0.9], voxel_m: 0.1}
images: {scale: 0.25, format: png}
seed: 20250601
clips: {train: 2, val: 1, frames: 12}
scene:
  size_min_m: [10.0, 8.0]
  size_max_m: [14.0, 11.0]
  pedestrians: 3
  special_postures: 3
  robots: 1
  clutter: 1.0
walk: {max_speed_mps: 1.2, max_turn_rate_radps: 0.4, head_height_m: 1.45, bob_m: 0.025,
       pitch_sway_deg: 1.5, roll_sway_deg: 1.0, clearance_m: 0.3}
ego_body:
  enabled: true
  shoulder_width_m: 0.50             # outer edge to outer edge
  shoulder_drop_m: 0.17              # shoulder top below the head (ego origin)
  torso_width_m: 0.30
  torso_depth_m: 0.22
  torso_height_m: 0.60
  arm_length_m: 0.30                 # upper arm
  arm_radius_m: 0.05
  arm_swing_deg: 20                  # at full walking speed
  carry_box: true
  box_size_m: [0.30, 0.40, 0.25]     # depth, width, height
  box_forward_m: 0.42                # box centre ahead of the head
  box_drop_m: 0.55                   # box centre below the head
