# Regression gate for the quick experiment (configs/experiments/quick.yaml, the main job): its
# result against results/baselines/quick.json (docs/GATES.md).
#
# On one machine with one thread count the run is bit-exact, so any difference there is a real
# change. Across machines the allowances follow the measured spread of the recipe with the weight
# average (results/runner/learning.md, finding 15): three seeds gave mIoU sd 0.36 pp (range 0.7),
# RayIoU sd 0.52 pp (range 1.0), geometric IoU sd 0.71 pp (range 1.4), floor IoU 93.3 / 90.3 /
# 90.6 %; one against two threads moved seed 0 by 1.33 / 1.34 / 0.76 pp. The drops allowed are the
# thread spread plus three seed standard deviations; the floors stay above the non-learned
# references (prior 7.6 / 1.7 / 20.1 %, lidar_sweep 11.6 / 11.9 / 72.2 % mIoU / RayIoU / geometric
# IoU on this data) and the model without painting (16.7 / 18.5 / 72.5 %).
checks:
  - metric: mIoU
    max_drop_pp: 2.5             # threads 1.33 + 3 x 0.36
    min_pct: 27.0                # the baseline less the allowed drop, rounded down
  - metric: RayIoU
    max_drop_pp: 3.0             # threads 1.34 + 3 x 0.52
    min_pct: 35.0                # the networks' issue floor
  - metric: geometric_IoU
    max_drop_pp: 3.0             # threads 0.76 + 3 x 0.71
    min_pct: 60.0                # the issue's floor; lidar_sweep reaches 72.2
  - metric: IoU/floor            # the class the quick model learns best: a broken head shows here first
    max_drop_pp: 5.0             # seeds 90.3-93.3, two threads 93.35
    min_pct: 80.0
  - metric: IoU/free
    min_pct: 80.0
same: [preset, config]
same_frames: true
