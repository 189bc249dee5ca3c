# Regression gate for the quick experiment (configs/experiments/quick.yaml, the main job): its
# result against results/baselines/quick.json (docs/GATES.md).
#
# A sanity gate, not a fine one. The quick model's numbers move by several points between runs
# that differ only in rounding or seed (the learning curve of one run went mIoU 14.4 -> 13.3 ->
# 11.0 -> 16.3 % and geometric IoU 65 -> 67 -> 50 -> 68 % on the val subset every 192 steps; no
# seed spread is measured yet). On one machine with one thread count the run is bit-exact, so any
# difference there is a real change; across machines only gross breakage (a model that learns
# nothing, below the non-learned references: prior 7.6 / 1.7 / 20.1 %, lidar_sweep 11.6 / 11.9 /
# 72.2 % mIoU / RayIoU / geometric IoU on this data) is a fair reason to fail.
checks:
  - metric: mIoU
    max_drop_pp: 6.0
    min_pct: 8.0                 # above the prior (7.5)
  - metric: RayIoU
    min_pct: 8.0
  - metric: geometric_IoU
    min_pct: 40.0                # twice the prior (19.9)
  - metric: IoU/floor            # the class the quick model learns best: a broken head shows here first
    max_drop_pp: 10.0
    min_pct: 60.0
  - metric: IoU/free
    min_pct: 80.0
# The result must come from the same metric configuration (grid, classes, mask, rays) and preset,
# over the same number of frames and clips.
same: [preset, config]
same_frames: true
