# Regression gate for the quick experiment (configs/experiments/quick.yaml, the main job): its
# result against results/baselines/quick.json (docs/GATES.md).
#
# A sanity gate, not a fine one. The quick model trains for 3 epochs at a high learning rate and
# its training is chaotic under float rounding: the same code and data trained with 2 and with 1
# torch thread (other reduction orders) gave mIoU 4.93 / 5.02 %, RayIoU 4.09 / 1.23 %, geometric
# IoU 20.57 / 13.28 %, free IoU 85.0 / 70.2 % (measured). On one machine with one thread count the
# run is bit-exact, so any difference there is a real change; across machines only gross breakage
# (a model that learns nothing, a broken head, a wrong grid or mask) is a fair reason to fail.
checks:
  - metric: mIoU
    max_drop_pp: 2.0
    min_pct: 3.0
  - metric: RayIoU
    min_pct: 0.5
  - metric: geometric_IoU
    min_pct: 8.0
  - metric: IoU/floor            # the class the quick model learns best: a broken head shows here first
    max_drop_pp: 10.0
    min_pct: 25.0
  - metric: IoU/free
    min_pct: 55.0
# The result must come from the same metric configuration (grid, classes, mask, rays) and preset,
# over the same number of frames and clips.
same: [preset, config]
same_frames: true
