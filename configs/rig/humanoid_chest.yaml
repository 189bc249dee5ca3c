# The head rig's sensors moved to the chest, for `hocc rig-coverage` (docs/RIG.md): the six cameras
# on a collar of radius 0.30 m around the torso, 0.35 m below the head (outside the arms' sweep,
# below the shoulders), the LiDAR on the chest's front, 0.20 m ahead and 0.25 m below the head, its
# rear half behind the torso. Same lenses and beams as humanoid_head.yaml; the ego frame (and the
# grid) stay at the head. A layout to compare, not a rig of the report.
name: humanoid_chest
cameras:
  - name: front
    model: kannala_brandt
    width: 960
    height: 768
    fov_deg: [118, 92]
    distortion: [-0.012, 0.0021, -0.0004, 0.0]
    T_ego_from_cam: {translation_m: [0.3000, 0.0000, -0.35], rpy_deg: [0, 0, 0]}
  - name: front_left
    model: kannala_brandt
    width: 960
    height: 768
    fov_deg: [118, 92]
    distortion: [-0.011, 0.0019, -0.0004, 0.0]
    T_ego_from_cam: {translation_m: [0.1500, 0.2598, -0.35], rpy_deg: [0, 0, 60]}
  - name: back_left
    model: kannala_brandt
    width: 960
    height: 768
    fov_deg: [118, 92]
    distortion: [-0.013, 0.0022, -0.0005, 0.0]
    T_ego_from_cam: {translation_m: [-0.1500, 0.2598, -0.35], rpy_deg: [0, 0, 120]}
  - name: back
    model: kannala_brandt
    width: 960
    height: 768
    fov_deg: [118, 92]
    distortion: [-0.012, 0.0020, -0.0004, 0.0]
    T_ego_from_cam: {translation_m: [-0.3000, 0.0000, -0.35], rpy_deg: [0, 0, 180]}
  - name: back_right
    model: kannala_brandt
    width: 960
    height: 768
    fov_deg: [118, 92]
    distortion: [-0.012, 0.0021, -0.0004, 0.0]
    T_ego_from_cam: {translation_m: [-0.1500, -0.2598, -0.35], rpy_deg: [0, 0, -120]}
  - name: front_right
    model: kannala_brandt
    width: 960
    height: 768
    fov_deg: [118, 92]
    distortion: [-0.011, 0.0020, -0.0004, 0.0]
    T_ego_from_cam: {translation_m: [0.1500, -0.2598, -0.35], rpy_deg: [0, 0, -60]}
lidar:
  name: lidar
  beams_deg: {min: -52.0, max: 7.0, count: 40}
  azimuth_step_deg: 0.2
  min_range_m: 0.1
  max_range_m: 40.0
  rate_hz: 10.0
  range_noise_m: 0.02
  T_ego_from_lidar: {translation_m: [0.20, 0.0, -0.25], rpy_deg: [0, 0, 0]}
