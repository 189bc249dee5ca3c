#!/usr/bin/env bash
# The repository's structural rules, as a test (docs/CONTRIBUTING.md):
#  1. dependencies point down the flow: each folder includes only the folders listed for it;
#  2. nothing in the build, the tests or the benchmarks reads outside the repository (no path to a
#     sibling folder such as ../shared).
# Usage: check_layout.sh SOURCE_DIR. Prints every violation; exit 1 if there is any.
set -u
src=${1:?usage: check_layout.sh SOURCE_DIR}
cd "$src" || exit 2
declare -A allowed=(
  [core]="core"
  [data]="core data"
  [metrics]="core metrics"
  [render]="core data metrics render"
  [models]="core models"
  [baselines]="core models baselines"
  [eval]="core data metrics render models baselines eval"
)
bad=0
for dir in "${!allowed[@]}"; do
  while IFS= read -r hit; do
    file=${hit%%:*}
    inc=$(sed -E 's/.*#include "([a-z_]+)\/.*/\1/' <<<"$hit")
    if [[ " ${allowed[$dir]} " != *" $inc "* ]]; then
      echo "layout: $file includes $inc/ (folder $dir may include: ${allowed[$dir]})"
      bad=1
    fi
  done < <(grep -rnE '^#include "[a-z_]+/' "$dir" --include='*.h' --include='*.cpp' | sed -E 's/^([^:]+):[0-9]+:/\1:/')
done
# Paths out of the repository in build files, tests and benchmarks.
while IFS= read -r hit; do
  echo "layout: reads outside the repository: $hit"
  bad=1
done < <(grep -rnE '(\.\./)+shared|CMAKE_SOURCE_DIR\}/\.\.' CMakeLists.txt cmake tests bench scripts .ci \
           --include='*.txt' --include='*.cmake' --include='*.cpp' --include='*.h' --include='*.sh' --include='run' 2>/dev/null |
         grep -v '^tests/structure/check_layout.sh')
[ "$bad" -eq 0 ] && echo "layout: ok"
exit "$bad"
