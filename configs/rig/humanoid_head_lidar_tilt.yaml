# The head rig with its LiDAR pitched 20 deg forward (nose down): beams from -72 to -13 deg ahead
# and from -32 to +27 deg behind, for `hocc rig-coverage` (docs/RIG.md). A layout to compare, not a
# rig of the report.
name: humanoid_head_lidar_tilt
cameras:
  - name: front
    model: kannala_brandt
    width: 960
    height: 768
    fov_deg: [118, 92]
    distortion: [-0.012, 0.0021, -0.0004, 0.0]
    T_ego_from_cam: {translation_m: [0.08, 0.0, 0.0], rpy_deg: [0, 0, 0]}
  - name: front_left
    model: kannala_brandt
    width: 960
    height: 768
    fov_deg: [118, 92]
    distortion: [-0.011, 0.0019, -0.0004, 0.0]
    T_ego_from_cam: {translation_m: [0.04, 0.0693, 0.0], rpy_deg: [0, 0, 60]}
  - name: back_left
    model: kannala_brandt
    width: 960
    height: 768
    fov_deg: [118, 92]
    distortion: [-0.013, 0.0022, -0.0005, 0.0]
    T_ego_from_cam: {translation_m: [-0.04, 0.0693, 0.0], rpy_deg: [0, 0, 120]}
  - name: back
    model: kannala_brandt
    width: 960
    height: 768
    fov_deg: [118, 92]
    distortion: [-0.012, 0.0020, -0.0004, 0.0]
    T_ego_from_cam: {translation_m: [-0.08, 0.0, 0.0], rpy_deg: [0, 0, 180]}
  - name: back_right
    model: kannala_brandt
    width: 960
    height: 768
    fov_deg: [118, 92]
    distortion: [-0.012, 0.0021, -0.0004, 0.0]
    T_ego_from_cam: {translation_m: [-0.04, -0.0693, 0.0], rpy_deg: [0, 0, -120]}
  - name: front_right
    model: kannala_brandt
    width: 960
    height: 768
    fov_deg: [118, 92]
    distortion: [-0.011, 0.0020, -0.0004, 0.0]
    T_ego_from_cam: {translation_m: [0.04, -0.0693, 0.0], rpy_deg: [0, 0, -60]}
lidar:
  name: lidar
  beams_deg: {min: -52.0, max: 7.0, count: 40}
  azimuth_step_deg: 0.2
  min_range_m: 0.1
  max_range_m: 40.0
  rate_hz: 10.0
  range_noise_m: 0.02
  T_ego_from_lidar: {translation_m: [0.0, 0.0, 0.12], rpy_deg: [0, 20, 0]}
