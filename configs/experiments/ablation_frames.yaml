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
findings:                    # two frames best (docs/REPORT.md, Findings)
  - {claim: Two frames beat one, better: frames_2, worse: frames_1, report: 55.73 / 61.32 against 52.79 / 60.49}
  - {claim: Two frames beat three, better: frames_2, worse: humanoidocc_small,
     report: 55.73 / 61.32 against 55.11 / 60.53}
  - {claim: Two frames beat four, better: frames_2, worse: frames_4, report: 55.73 / 61.32 against 54.3 / 60.63}
