# The report's modality ablation on the quick profile: HumanoidOcc small with camera + LiDAR (the
# main job's model), camera only and LiDAR only, trained and evaluated alike. Shares out/quick with
# the main job, so the dataset and the camera + LiDAR run are reused from it.
#   hocc run --config configs/experiments/ablation_modality.yaml
# The quick model's training is chaotic under float rounding (docs/GATES.md): differences of a few
# points between these rows are within what rounding alone gives.
name: ablation_modality
base: main_quick.yaml        # its data, annotation, prediction, evaluation and report stages
stages:
  models:
    - name: humanoidocc_small
      config: configs/models/humanoidocc_small.yaml
      settings: {modality: camera+lidar}
    - name: camera_only
      config: configs/models/humanoidocc_small.yaml
      override: {network: {modality: camera, lidar_skip: none, painting: false}}
      main: false
    - name: lidar_only
      config: configs/models/humanoidocc_small.yaml
      override: {network: {modality: lidar, painting: false}}
      main: false
ablations:
  - name: modality
    title: Input modality
    variable: modality
    runs: [camera_only, lidar_only, humanoidocc_small]
findings:                    # cameras give semantics, LiDAR geometry, fusion both (docs/REPORT.md, Findings)
  - {claim: Cameras give semantics, better: camera_only, worse: lidar_only, metrics: [mIoU],
     report: 50.37 against 48.61}
  - {claim: LiDAR gives geometry, better: lidar_only, worse: camera_only, metrics: [RayIoU],
     report: 59.01 against 55.98}
  - {claim: Fusion beats cameras alone, better: humanoidocc_small, worse: camera_only,
     report: 55.73 / 61.32 against 50.37 / 55.98}
  - {claim: Fusion beats LiDAR alone, better: humanoidocc_small, worse: lidar_only,
     report: 55.73 / 61.32 against 48.61 / 59.01}
