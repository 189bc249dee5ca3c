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
