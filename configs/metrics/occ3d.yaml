# Occ3D-nuScenes exactly as published (spec metrics.md sections 2 and 4):
# CVPR 2023 mIoU with the camera mask (free = 17 in the matrix, mean over 0..16), and SparseOcc's
# RayIoU: 14040 synthetic rays (39 pitches x 360 azimuths), origins = LiDAR positions of the
# scene's frames within |x|,|y| < 39 m (at most 8), thresholds 1, 2, 4 m.
preset: occ3d
grid: {range_m: [-40, -40, -1.0, 40, 40, 5.4], voxel_m: 0.4}
classes: occ3d
mask: camera
nan_rule: cvpr2023
rays:
  pattern: sparseocc
  variants:
    - {name: RayIoU, thresholds_m: [1, 2, 4]}
  origin_precision: float64
  origin_limit_m: 39
  max_origins: 8
  things: [car, truck, construction_vehicle, bus, trailer, motorcycle, bicycle, pedestrian]  # RayPQ thing classes (SparseOcc ray_pq.py)
bootstrap: {resamples: 1000, seed: 0}
