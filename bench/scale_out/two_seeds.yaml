# The smoke dataset and HumanoidOcc small trained with two seeds, one CPU per job: the stages of
# the two seeds do not need each other, so Slurm runs them side by side on a 2-core node
# (bench/scale_out/local_vs_slurm.sh; run the local side with HOCC_THREADS=1 for the same threads).
name: two_seeds
out_dir: out/two_seeds
seeds: [0, 1]
stages:
  simulate:
    config: configs/data/home_smoke.yaml
  annotate:
    poses: gt
  models:
    - name: humanoidocc_small
      config: configs/models/humanoidocc_small.yaml
      max_steps: 40
  predict:
    split: val
  eval:
    preset: humanoid
slurm:
  default: {cpus: 1}
