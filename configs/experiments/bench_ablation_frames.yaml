# The frames ablation on the bench profile (docs/EXPERIMENTS.md, "The bench profile"): the models and
# findings of ablation_frames.yaml on home_bench, 3 seeds each; shares out/bench with bench_main.yaml.
#   hocc run --config configs/experiments/bench_ablation_frames.yaml
base: ablation_frames.yaml
name: bench_ablation_frames
out_dir: out/bench
seeds: [0, 1, 2]
stages:
  simulate:
    config: configs/data/home_bench.yaml
