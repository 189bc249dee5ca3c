# The head rig with 4 cameras instead of 6 (front, left, back, right at yaws 0, 90, 180, -90 on the
# same 8 cm ring; same lenses, 118 x 92 deg: neighbours overlap about 28 deg instead of 58), for
# `hocc rig-coverage` (docs/RIG.md). A layout to compare, not a rig of the report.
name: humanoid_head_4cam
cameras:
  - name: front
    model: kannala_brandt
    width: 960
    height: 768
    fov_deg: [118, 92]
    distortion: [-0.012, 0.0021, -0.0004, 0.0]
    T_ego_from_cam: {translation_m: [0.08, 0.0, 0.0], rpy_deg: [0, 0, 0]}
  - name: left
    model: kannala_brandt
    width: 960
    height: 768
    fov_deg: [118, 92]
    distortion: [-0.011, 0.0019, -0.0004, 0.0]
    T_ego_from_cam: {translation_m: [0.0, 0.08, 0.0], rpy_deg: [0, 0, 90]}
  - name: back
    model: kannala_brandt
    width: 960
    height: 768
    fov_deg: [118, 92]
    distortion: [-0.012, 0.0020, -0.0004, 0.0]
    T_ego_from_cam: {translation_m: [-0.08, 0.0, 0.0], rpy_deg: [0, 0, 180]}
  - name: right
    model: kannala_brandt
    width: 960
    height: 768
    fov_deg: [118, 92]
    distortion: [-0.011, 0.0020, -0.0004, 0.0]
    T_ego_from_cam: {translation_m: [0.0, -0.08, 0.0], rpy_deg: [0, 0, -90]}
lidar:
  name: lidar
  beams_deg: {min: -52.0, max: 7.0, count: 40}
  azimuth_step_deg: 0.2
  min_range_m: 0.1
  max_range_m: 40.0
  rate_hz: 10.0
  range_noise_m: 0.02
  T_ego_from_lidar: {translation_m: [0.0, 0.0, 0.12], rpy_deg: [0, 0, 0]}
