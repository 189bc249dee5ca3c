# The report's temporal ablation on the quick profile: HumanoidOcc small with 1, 2, 3 and 4 frames
# (0..3 past BEV features warped into the current frame; the main job's model uses 3). Shares
# out/quick with the main job.
#   hocc run --config configs/experiments/ablation_frames.yaml
# The quick model's training is chaotic under float rounding (docs/GATES.md): differences of a few
# points between these rows are within what rounding alone gives.
name: ablation_frames
base: main_quick.yaml        # its data, annotation, prediction, evaluation and report stages
stages:
  models:
    - name: frames_1
      config: configs/models/humanoidocc_small.yaml
      override: {network: {past_frames: 0}}
      main: false
    - name: frames_2
      config: configs/models/humanoidocc_small.yaml
      override: {network: {past_frames: 1}}
      main: false
    - name: humanoidocc_small
      config: configs/models/humanoidocc_small.yaml
    - name: frames_4
      config: configs/models/humanoidocc_small.yaml
      override: {network: {past_frames: 3}}
      main: false
ablations:
  - name: frames
    title: Temporal frames
    variable: frames
    runs: [frames_1, frames_2, humanoidocc_small, frames_4]
