#!/usr/bin/env bash
# End-to-end checks of skelsym-skeleton as a user runs it: exit codes for every class of bad
# input (never a signal), no output left behind on failure, input never overwritten, and
# byte-identical output for two separate runs (two processes, so address-space randomization
# differs between them).
set -u
tool=$1; data=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
source "$(dirname "$0")/cli_common.sh"

# --- usage errors: exit 2
expect 2 "no arguments" -- "$tool"
expect 2 "missing -o" -- "$tool" "$data/meshes/cgal/cactus.off"
expect 2 "unknown flag" -- "$tool" "$data/meshes/cgal/cactus.off" -o "$work/s.obj" --no-such-flag
expect 2 "-o given a .json name" -- "$tool" "$data/meshes/cgal/cactus.off" -o "$work/s.json"
expect 2 "bad number" -- "$tool" "$data/meshes/cgal/cactus.off" -o "$work/s.obj" --prune-length abc
expect 0 "--help" -- "$tool" --help
expect 0 "--version" -- "$tool" --version

# --- bad input: exit 1 with a one-line reason, no output written
printf 'OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n' > "$work/truncated.off"
printf 'OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n' > "$work/nan.off"
printf 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n' > "$work/index.off"
printf 'OFF\n0 0 0\n' > "$work/empty.off"
printf 'this is not a mesh\n\x01\x02\x03' > "$work/garbage.off"
printf 'ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty float x\nproperty float y\nproperty float z\nend_header\n\x00\x00' > "$work/truncated.ply"
cp "$data/meshes/cgal/cactus.off" "$work/cactus.xyz3"
# open mesh that repair may not fill (hole bigger than allowed), and several components
for f in truncated.off nan.off index.off empty.off garbage.off truncated.ply cactus.xyz3; do
  expect 1 "bad input $f" -- "$tool" "$work/$f" -o "$work/out-$f.obj" --json "$work/out-$f.json"
  if [ -e "$work/out-$f.obj" ] || [ -e "$work/out-$f.json" ]; then echo "FAIL $f: output written"; fails=$((fails+1)); fi
done
expect 1 "missing file" -- "$tool" "$work/does-not-exist.off" -o "$work/s.obj"
expect 1 "open mesh, holes too big" -- "$tool" "$data/meshes/hsis_rigged/cylinder.obj" -o "$work/s.obj" --max-hole 0.01
expect 1 "several components" -- "$tool" "$data/meshes/hsis_rigged/wolf_clean.obj" -o "$work/s.obj"
grep -q "largest-component" "$work/err.txt" || { echo "FAIL several components: message does not name --largest-component"; fails=$((fails+1)); }
expect 1 "negative fork option" -- "$tool" "$data/meshes/cgal/cactus.off" -o "$work/s.obj" --fork-reach -1
if ! grep -q "max_reach_ratio" "$work/err.txt" || grep -q "skeleton\.\.\." "$work/err.txt"; then
  echo "FAIL negative fork option: not refused before the contraction"; sed 's/^/  | /' "$work/err.txt" | head -5; fails=$((fails+1))
fi

# --- the input is never overwritten
cp "$data/meshes/cgal/cactus.off" "$work/in.obj.off"
cp "$data/meshes/cgal/cactus.off" "$work/keep.off"
expect 1 "output == input" -- "$tool" "$work/keep.off" -o "$work/keep.off"
cmp -s "$work/keep.off" "$data/meshes/cgal/cactus.off" || { echo "FAIL input was modified"; fails=$((fails+1)); }

# --- determinism: two processes, same bytes
expect 0 "run 1" -- "$tool" "$data/meshes/cgal/homer.off" -o "$work/a.obj" --json "$work/a.json" -q
expect 0 "run 2" -- "$tool" "$data/meshes/cgal/homer.off" -o "$work/b.obj" --json "$work/b.json" -q
if ! cmp -s "$work/a.obj" "$work/b.obj" || ! cmp -s "$work/a.json" "$work/b.json"; then
  echo "FAIL determinism: two runs differ"; fails=$((fails+1))
else passes=$((passes+1)); fi
# an open mesh is repaired (documented) and gives a skeleton
expect 0 "open mesh repaired" -- "$tool" "$data/meshes/libigl/camel_b.obj" -o "$work/camel.obj" -q

echo "$passes passed, $fails failed"
[ "$fails" -eq 0 ]
