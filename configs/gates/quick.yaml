# Regression gate for the quick experiment (configs/experiments/quick.yaml, the main job): its
# result against results/baselines/quick.json (docs/GATES.md).
#
# On one machine with one thread count the run is bit-exact, so any difference there is a real
# change. Across machines the allowances follow the measured spread of the recipe
# (results/runner/learning.md, finding 10): three seeds gave mIoU sd 1.23 pp (range 2.2),
# RayIoU sd 2.82 pp (range 4.9), geometric IoU sd 0.09 pp; one against two threads moved them by
# 0.15 / 1.48 / 0.80 pp. The drops allowed are about three standard deviations; the floors stay
# above the non-learned references (prior 7.6 / 1.7 / 20.1 %, lidar_sweep 11.6 / 11.9 / 72.2 % mIoU /
# RayIoU / geometric IoU on this data) and the model without painting (16.7 / 18.5 / 72.5 %).
checks:
  - metric: mIoU
    max_drop_pp: 4.0             # 3.3 sd of the seeds
    min_pct: 25.0                # above lidar_sweep (11.6) and the model without painting (16.7)
  - metric: RayIoU
    max_drop_pp: 8.0             # 2.8 sd of the seeds, plus the thread spread
    min_pct: 30.0                # above the model without painting (18.5)
  - metric: geometric_IoU
    max_drop_pp: 3.0             # seeds 0.09 sd, threads 0.8
    min_pct: 60.0                # the issue's floor; lidar_sweep reaches 72.2
  - metric: IoU/floor            # the class the quick model learns best: a broken head shows here first
    max_drop_pp: 5.0             # seeds 90.1-92.9, two threads 93.1
    min_pct: 80.0
  - metric: IoU/free
    min_pct: 80.0
# The result must come from the same metric configuration (grid, classes, mask, rays) and preset,
# over the same number of frames and clips.
same: [preset, config]
same_frames: true
