# hocc's humanoid preset (spec metrics.md section 7): the report's 200 x 200 x 24 grid at 0.1 m,
# the home class set (free = 0, mean over 1..12), camera mask; RayIoU "following SparseOcc"
# (same rays, traversal and thresholds 1, 2, 4 m) with origins = LiDAR positions of the clip's
# frames in the current ego frame (|x|, |y| < 9 m, at most 8). Extra, clearly named:
# RayIoU-fine (0.25, 0.5, 1.0 m: the 1/2/4 m thresholds scaled to the 0.1 m voxel) on the same
# rays, and mIoU / RayIoU per xy distance band from the ego (0-2, 2-5, 5-10 m).
preset: humanoid
grid: {range_m: [-10, -10, -1.5, 10, 10, 0.9], voxel_m: 0.1}
classes: home
mask: camera
nan_rule: cvpr2023
rays:
  pattern: sparseocc
  variants:
    - {name: RayIoU, thresholds_m: [1, 2, 4]}
    - {name: RayIoU-fine, thresholds_m: [0.25, 0.5, 1.0]}
  origin_precision: float64
  origin_limit_m: 9
  max_origins: 8
  things: [pedestrian, robot]  # RayPQ thing classes: the boxed, moving objects
bands_m: [[0, 2], [2, 5], [5, 10]]
bootstrap: {resamples: 1000, seed: 0}
