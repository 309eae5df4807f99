#!/usr/bin/env bash
# The Python module as `cmake --install` installs it: into a temporary prefix (components Runtime and Python),
# then the README's example run by Debian's python3 from another directory with only the installed module on
# its path. Checks that the module and libh2rat are the installed ones (RPATH), and that the answer's
# probabilities equal the installed h2rat_infer --json's on the same frame within 1e-5.
#   bash tests/python/check_python_install.sh BUILD_DIR SOURCE_DIR PYTHON
set -euo pipefail
build=$1 src=$2 python=$3
tmp=$(mktemp -d "${TMPDIR:-/tmp}/h2rat_python_install.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
for component in Runtime Python; do
  cmake --install "$build" --prefix "$prefix" --component $component >> "$tmp/install.log" ||
    { cat "$tmp/install.log"; exit 1; }
done
module=$(find "$prefix" -name 'h2rat.cpython-*.so' | head -1)
[ -n "$module" ] || { echo "no h2rat.cpython-*.so installed under $prefix:"; cat "$tmp/install.log"; exit 1; }
echo "installed: ${module#"$prefix"/}"
case "$module" in
  "$prefix"/lib/python3/dist-packages/*|"$prefix"/lib/python3.*/dist-packages/*) ;;
  *) echo "the module is not in a dist-packages folder Debian's python3 reads: $module"; exit 1 ;;
esac
frame=$src/tests/model/frames/K-P1-0000001001.png
reminder="your fingers won't close around that cup"
cd "$tmp"
"$prefix/bin/h2rat_infer" --threads 2 --image "$frame" --reminder "$reminder" --json > "$tmp/infer.json"
PYTHONPATH=$(dirname "$module") PYTHONDONTWRITEBYTECODE=1 "$python" - "$prefix" "$frame" "$reminder" "$tmp/infer.json" <<'PY'
import json, sys
prefix, frame, reminder, infer = sys.argv[1:]
import cv2, h2rat
assert h2rat.__file__.startswith(prefix + "/"), f"imported {h2rat.__file__}, not the installed module"
maps = open("/proc/self/maps").read()
libs = sorted({line.split()[-1] for line in maps.splitlines() if "libh2rat.so" in line})
assert libs and all(l.startswith(prefix + "/") for l in libs), f"libh2rat loaded from {libs}, not {prefix}"
answer = h2rat.Engine(threads=2).assess(cv2.imread(frame), reminder)   # the README's example
print(answer["type"], answer["probabilities"])
cli = json.load(open(infer))
worst = max(abs(answer["probabilities"][k] - v) for k, v in cli["probabilities"].items())
assert answer["type"] == cli["type"] and worst <= 1e-5, (answer["probabilities"], cli["probabilities"])
print(f"installed module = installed h2rat_infer --json (largest probability difference {worst:.2g}); libh2rat {libs[0]}")
PY
echo "python install test: ok"
