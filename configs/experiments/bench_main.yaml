# The bench profile's main table (docs/EXPERIMENTS.md, "The bench profile"): main_quick's models,
# recipe and findings on home_bench (32 train / 16 val homes), each learned model with 3 seeds.
# Long: see the cost table in docs/EXPERIMENTS.md; every stage is cached, so the run can stop and
# go on in later sittings (`hocc run` again), and the ablations below reuse its dataset and models.
#   hocc run --config configs/experiments/bench_main.yaml
base: main_quick.yaml
name: bench_main
out_dir: out/bench
seeds: [0, 1, 2]
stages:
  simulate:
    config: configs/data/home_bench.yaml
