#!/usr/bin/env bash
# Coverage-guided fuzzing of the readers of user files with libFuzzer (docs/ROBUSTNESS.md): builds
# the `fuzz` preset (clang, AddressSanitizer + UBSan, every library instrumented), then runs each
# target of tests/fuzz/ for SECONDS on one core, starting from a valid file of its reader and the
# committed corpus (tests/robustness/corpus/, configs/data/), and writes a table of executions,
# coverage, corpus size and findings to OUT. A finding (a crash, a sanitizer report, an exception
# that is not an InputError naming the file) is kept as build/fuzz/findings/<reader>/crash-*; the
# script exits 1 when this run found one (earlier runs' files are kept, not counted). The grown
# corpora stay in build/fuzz/corpus/ (a rerun continues).
# Usage: [JOBS=n] bench/robustness/fuzz.sh [SECONDS] [OUT] [READERS]
#        (defaults: 1 target at a time, 600 s, results/robustness/libfuzzer.md, every reader)
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-600}
out=${2:-results/robustness/libfuzzer.md}
readers=${3:-labels_npz lidar_pcd data_config dataset_yaml clip_json report_manifest}
jobs=${JOBS:-1}
export CCACHE_DIR=${CCACHE_DIR:-$HOME/.cache/ccache} CCACHE_BASEDIR=$PWD CCACHE_NOHASHDIR=true
cmake --preset fuzz > /dev/null
cmake --build --preset fuzz -j "$(nproc)" > build/fuzz.log 2>&1 || { tail -20 build/fuzz.log; exit 1; }
corpus_of() {  # the committed seeds of a reader
  case $1 in
    lidar_pcd) echo tests/robustness/corpus/pcd ;;
    data_config) echo configs/data ;;
    report_manifest) echo tests/robustness/corpus/manifest ;;
  esac
}
fuzz_one() {  # fuzz_one READER: runs it, leaves its table row in build/fuzz/findings/READER.row
  local r=$1 work=build/fuzz/corpus/$1 findings=build/fuzz/findings/$1
  local bin=build/fuzz/tests/fuzz/fuzz_$1 log=build/fuzz/findings/$1.log
  mkdir -p "$work" "$findings"
  HOCC_FUZZ_SEED_DIR=$work "$bin" -runs=0 "$work" > /dev/null 2>&1
  local start rc wall execs cov ft files crashes stamp=build/fuzz/findings/$1.start
  touch "$stamp"  # findings of earlier runs stay in $findings but are not this run's
  start=$(date +%s)
  set +e
  # -rss_limit_mb: a reader must bound its work by the input's size (a 2 GB allocation is a finding).
  "$bin" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=30 -print_final_stats=1 \
    -artifact_prefix="$findings/" "$work" $(corpus_of "$r") > "$log" 2>&1
  rc=$?
  set -e
  wall=$(( $(date +%s) - start ))
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo 0)
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo 0)
  files=$(find "$work" -type f | wc -l)
  crashes=$(find "$findings" -type f -newer "$stamp" | wc -l)
  echo "| $r | $wall | $execs | $cov | $ft | $files | $crashes | $rc |" > "build/fuzz/findings/$r.row"
  if [ -t 2 ]; then echo "fuzz $r: $execs inputs in $wall s, coverage $cov, $crashes findings (exit $rc)" >&2; fi
}
# JOBS targets side by side (one core each).
running=0
for r in $readers; do
  fuzz_one "$r" &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then wait -n; running=$((running - 1)); fi
done
wait
rows=()
found=0
for r in $readers; do
  row=$(cat "build/fuzz/findings/$r.row")
  rows+=("${row% * |}")  # without the exit status column
  case $row in *"| 0 | 0 |") ;; *) found=1 ;; esac
done
mkdir -p "$(dirname "$out")"
{
  echo "# libFuzzer runs of the readers of user files"
  echo
  echo "\`JOBS=$jobs bench/robustness/fuzz.sh $seconds\` on $(date -u +%Y-%m-%d), $(nproc) cores, $jobs target(s) at a time;"
  echo "clang $(clang++ --version | head -1 | grep -o '[0-9][0-9.]*' | head -1), AddressSanitizer + UBSan, -O1."
  echo "Coverage: libFuzzer's edges (cov) and features (ft) at the end; corpus: files kept."
  echo
  echo "| reader | seconds | inputs run | cov | ft | corpus | findings |"
  echo "|---|---:|---:|---:|---:|---:|---:|"
  printf '%s\n' "${rows[@]}"
} > "$out"
cat "$out"
exit $found
