# Regression gate for the quick experiment (configs/experiments/quick.yaml, the main job): its
# result against results/baselines/quick.json (docs/GATES.md): the main job's model (the T = 3
# recipe of humanoidocc_small.yaml, two threads) scored on its ground truth with instances, mIoU
# 33.48, RayIoU 42.67, geometric IoU 69.65, RayPQ 26.33 %.
#
# On one machine with one thread count the run is bit-exact, so any difference there is a real
# change. Across machines the allowances follow the measured spread (results/runner/learning.md):
# one against two threads moved this recipe by 1.56 / 1.27 / 0.27 pp (finding 25) and RayPQ by
# 1.50 pp (24.83 against 26.33 %); three seeds of the T = 2 recipe gave sd 0.36 / 0.52 / 0.71 pp
# (finding 15; the T = 3 recipe's seed spread is not measured yet). The drops allowed are the
# thread spread plus three of those seed standard deviations; RayPQ, whose seed spread is not
# measured, gets a wider 5 pp. The floors stay above the non-learned references (prior 7.55 / 1.48
# / 21.48 / 0.00 %, lidar_sweep 10.67 / 11.88 / 67.36 / 10.80 % mIoU / RayIoU / geometric IoU /
# RayPQ on this data) and the model without painting (16.7 / 18.5 / 72.5 %).
checks:
  - metric: mIoU
    max_drop_pp: 2.7             # threads 1.56 + 3 x 0.36
    min_pct: 30.0                # the networks' issue floor (the baseline less the drop: 30.78)
  - metric: RayIoU
    max_drop_pp: 3.0             # threads 1.27 + 3 x 0.52
    min_pct: 35.0                # the networks' issue floor
  - metric: geometric_IoU
    max_drop_pp: 3.0             # threads 0.27 + 3 x 0.71
    min_pct: 60.0                # the issue's floor; lidar_sweep reaches 67.36
  - metric: RayPQ
    max_drop_pp: 5.0             # threads 1.50; seed spread unmeasured
    min_pct: 15.0                # lidar_sweep reaches 10.80
  - metric: IoU/floor            # the class the quick model learns best: a broken head shows here first
    max_drop_pp: 5.0             # seeds 90.3-93.3, two threads 93.35
    min_pct: 80.0
  - metric: IoU/free
    min_pct: 80.0
same: [preset, config]
same_frames: true
