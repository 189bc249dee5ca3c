# The report's distortion ablation on the quick profile: reference points projected through the
# distorted camera model (the main job's model), through a plain pinhole model on the raw images
# (the distortion ignored), and raw images undistorted to that pinhole camera with OpenCV's remap
# first. Shares out/quick with the main job.
#   hocc run --config configs/experiments/ablation_distortion.yaml
# The quick model's training is chaotic under float rounding (docs/GATES.md): differences of a few
# points between these rows are within what rounding alone gives.
name: ablation_distortion
base: main_quick.yaml        # its data, annotation, prediction, evaluation and report stages
stages:
  models:
    - name: humanoidocc_small
      config: configs/models/humanoidocc_small.yaml
      settings: {projection: distortion_aware}
    - name: pinhole_raw
      config: configs/models/humanoidocc_small.yaml
      override: {network: {projection: pinhole}}
      settings: {projection: pinhole on raw images}
      main: false
    - name: undistorted
      config: configs/models/humanoidocc_small.yaml
      override: {network: {projection: pinhole, image_input: undistorted}}
      settings: {projection: pinhole on undistorted images}
      main: false
ablations:
  - name: distortion
    title: Distortion handling
    variable: projection
    runs: [pinhole_raw, undistorted, humanoidocc_small]
findings:                    # the report's ordering (docs/REPORT.md, Findings)
  - {claim: Undistorting the images beats pinhole projection of raw images, better: undistorted,
     worse: pinhole_raw, report: 47.41 / 53.46 against 46.23 / 52.54}
  - {claim: Distortion-aware projection of raw images beats undistorting them, better: humanoidocc_small,
     worse: undistorted, report: 47.92 / 53.97 against 47.41 / 53.46}
