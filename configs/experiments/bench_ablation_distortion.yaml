# The distortion ablation on the bench profile (docs/EXPERIMENTS.md, "The bench profile"): the models and
# findings of ablation_distortion.yaml on home_bench, 3 seeds each; shares out/bench with bench_main.yaml.
#   hocc run --config configs/experiments/bench_ablation_distortion.yaml
base: ablation_distortion.yaml
name: bench_ablation_distortion
out_dir: out/bench
seeds: [0, 1, 2]
stages:
  simulate:
    config: configs/data/home_bench.yaml
