# Humanoid preset with RayIoU-fine cast along the rig LiDAR's own beam pattern
# (configs/rig/humanoid_head.yaml: 40 beams from -52 to +7 deg, here 1 deg azimuth steps)
# instead of SparseOcc's synthetic pattern. Named so in the result: preset humanoid-rig-lidar.
preset: humanoid-rig-lidar
grid: {range_m: [-10, -10, -1.5, 10, 10, 0.9], voxel_m: 0.1}
classes: home
mask: camera
nan_rule: cvpr2023
rays:
  pattern:
    elevations_deg: [-52.0, -50.487, -48.974, -47.462, -45.949, -44.436, -42.923, -41.41, -39.897, -38.385,
                     -36.872, -35.359, -33.846, -32.333, -30.821, -29.308, -27.795, -26.282, -24.769, -23.256,
                     -21.744, -20.231, -18.718, -17.205, -15.692, -14.179, -12.667, -11.154, -9.641, -8.128,
                     -6.615, -5.103, -3.59, -2.077, -0.564, 0.949, 2.462, 3.974, 5.487, 7.0]
    azimuth_step_deg: 1.0
  variants:
    - {name: RayIoU-fine, thresholds_m: [0.25, 0.5, 1.0]}
  origin_limit_m: 9
  max_origins: 8
  things: [pedestrian, robot]  # RayPQ thing classes: the boxed, moving objects
bands_m: [[0, 2], [2, 5], [5, 10]]
bootstrap: {resamples: 1000, seed: 0}
