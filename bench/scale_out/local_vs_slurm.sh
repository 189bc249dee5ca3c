#!/usr/bin/env bash
# Wall time of one experiment run locally and through a single-node Slurm cluster on this
# machine (scripts/local_slurm.sh), alternating, from an empty out dir each time; prints a Markdown
# table (medians and their ratio) and (Slurm - local) / jobs: the cost per job of a chain, negative
# when Slurm runs independent stages side by side.
#   bash bench/scale_out/local_vs_slurm.sh [EXPERIMENT.yaml] [REPEATS]   (from the source folder)
set -euo pipefail
exp=${1:-configs/experiments/smoke.yaml}
reps=${2:-3}
hocc=./build/default/bin/hocc
work=$(mktemp -d)
trap 'bash scripts/local_slurm.sh stop "$work/cluster" >/dev/null 2>&1 || true; rm -rf "$work"' EXIT
export SLURM_CONF
SLURM_CONF=$(bash scripts/local_slurm.sh start "$work/cluster")
wall() {  # seconds of one run from an empty out dir
  rm -rf "$work/out"
  local t0 t1
  t0=$(date +%s.%N)
  "$hocc" run --config "$exp" --out-dir "$work/out" "$@" > "$work/log" 2>&1 || { cat "$work/log" >&2; exit 1; }
  t1=$(date +%s.%N)
  python3 -c "print(f'{$t1 - $t0:.1f}')"
}
local_s=() slurm_s=()
for _ in $(seq "$reps"); do
  local_s+=("$(wall)")
  slurm_s+=("$(wall --executor slurm)")
done
stages=$(grep -c "submitted as Slurm job" "$work/log")
python3 - "$exp" "$stages" "${local_s[*]}" "${slurm_s[*]}" <<'PY'
import statistics, sys
exp, stages = sys.argv[1], int(sys.argv[2])
loc = [float(x) for x in sys.argv[3].split()]
slu = [float(x) for x in sys.argv[4].split()]
ml, ms = statistics.median(loc), statistics.median(slu)
print(f"| experiment | runs | local median (s) | Slurm median (s) | Slurm / local | jobs | (Slurm - local) / jobs (s) |")
print(f"|---|---:|---:|---:|---:|---:|---:|")
print(f"| `{exp}` | {len(loc)} + {len(slu)} | {ml:.1f} | {ms:.1f} | {ms / ml:.2f} | {stages} | {(ms - ml) / stages:.1f} |")
print()
print("local: " + ", ".join(f"{x:.1f}" for x in loc) + " s; Slurm: " + ", ".join(f"{x:.1f}" for x in slu) + " s")
PY
