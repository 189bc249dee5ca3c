# Regression gate for the quick experiment (configs/experiments/quick.yaml, the main job): its
# result against results/baselines/quick.json (docs/GATES.md): the main job's model (seed 0, two
# threads) scored on its ground truth with instances, mIoU 30.02, RayIoU 39.13, geometric IoU
# 71.25, RayPQ 23.07 %, made on 2026-12-25; the machine of 2026-12-18 gives the same bytes.
#
# On one machine with one thread count the run is bit-exact, so any difference there is a real
# change. Across machines, thread counts and seeds the same recipe is a draw of float rounding
# (results/runner/learning.md, finding 31): eight draws (seeds 0-2 with two threads and with one,
# an AMX machine with two and with one) gave mIoU 30.02-33.48 % (mean 31.51, sd 1.12), RayIoU
# 38.77-42.87 (40.63, sd 1.55), geometric IoU 69.65-71.89 (71.05, sd 0.91); RayPQ six draws
# 23.07-26.53 (25.44, sd 1.31), IoU/floor five 90.55-93.35 (92.74, sd 1.23). The baseline is the
# lowest mIoU of them. Each drop allowed ends at the one-sided 99 % prediction bound of a new draw
# (mean - t(0.99, n-1) sd sqrt(1 + 1/n)), so an unchanged tree on another machine fails about once
# in a hundred runs, and a model that lost a few points fails. The floors stay far above the
# non-learned references (prior 7.55 / 1.48 / 21.48 / 0.00 %, lidar_sweep 10.67 / 11.88 / 67.36 /
# 10.80 % mIoU / RayIoU / geometric IoU / RayPQ on this data) and the model without painting
# (16.7 / 18.5 / 72.5 %); the networks' issue floors (30 / 35 / 60 %) are properties of the
# recipe over draws (every draw above met them), not of one run.
checks:
  - metric: mIoU
    max_drop_pp: 2.1             # bound 27.93 %
    min_pct: 25.0
  - metric: RayIoU
    max_drop_pp: 3.5             # bound 35.69 %
    min_pct: 30.0
  - metric: geometric_IoU
    max_drop_pp: 3.1             # bound 68.17 %
    min_pct: 60.0                # lidar_sweep reaches 67.36
  - metric: RayPQ
    max_drop_pp: 2.4             # bound 20.69 % (six draws: t 3.36)
    min_pct: 15.0                # lidar_sweep reaches 10.80
  - metric: IoU/floor            # the class the quick model learns best: a broken head shows here first
    max_drop_pp: 5.7             # bound 87.71 % (five draws: t 3.75)
    min_pct: 80.0
  - metric: IoU/free
    min_pct: 80.0
same: [preset, config]
same_frames: true
