# The report's head rig: 6 wide-angle cameras (118 x 92 deg each; one front, one back, two per
# side at yaws 0, +-60, +-120, 180) and one 40-beam LiDAR over 59 deg (modelled on a Livox
# Mid-360: 10 Hz, 0.1 m blind zone, ~2 cm range noise), mounted on a head about 1.5 m above the floor.
# Extrinsics are in the ego frame of a level head (x forward, y left, z up; origin at the head).
# Cameras are given by their body pose (x forward along the optical axis); rpy in degrees.
# Choices where the report is silent: Kannala-Brandt lenses, camera ring radius 8 cm, LiDAR 12 cm
# above the cameras with beams from -52 to +7 deg so the floor near the feet is seen.
name: humanoid_head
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
  T_ego_from_lidar: {translation_m: [0.0, 0.0, 0.12], rpy_deg: [0, 0, 0]}
