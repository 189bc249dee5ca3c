#!/usr/bin/env bash
# Every C++ source of the repository is laid out as .clang-format says (docs/CONTRIBUTING.md).
# Usage: check_format.sh SOURCE_DIR. Prints each file that differs with the first lines of its
# diff; exit 1 if there is any. Fix with: git ls-files '*.cpp' '*.h' | xargs clang-format -i
set -u
src=${1:?usage: check_format.sh SOURCE_DIR}
cd "$src" || exit 2
fmt=$(command -v clang-format || command -v clang-format-14) || { echo "format: clang-format not found (scripts/setup.sh installs it)"; exit 1; }
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files -co --exclude-standard '*.cpp' '*.h')
else
  mapfile -t files < <(find . -path ./build -prune -o \( -name '*.cpp' -o -name '*.h' \) -print)
fi
bad=0
for f in "${files[@]}"; do
  [ -f "$f" ] || continue
  if ! d=$("$fmt" --style=file "$f" | diff -u "$f" -); then
    echo "format: $f is not formatted (.clang-format):"
    head -n 12 <<<"$d"
    bad=1
  fi
done
[ "$bad" -eq 0 ] && echo "format: ok (${#files[@]} files)"
exit "$bad"
