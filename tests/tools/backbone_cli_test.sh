#!/usr/bin/env bash
# End-to-end checks of skelsym-backbone: report contents on a real model, exit codes for bad
# input (never a signal), no output on failure, determinism across processes for a seed.
set -u
skeleton_tool=$1; tool=$2; data=$3
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
source "$(dirname "$0")/cli_common.sh"
mesh="$data/meshes/cgal/homer.off"
expect 0 "skeleton" -- "$skeleton_tool" "$mesh" -o "$work/s.obj" --json "$work/s.json" -q
expect 0 "backbone from skeleton" -- "$tool" "$mesh" --skeleton "$work/s.json" -o "$work/r1.json" --obj "$work/r1.obj" -q
expect 0 "backbone, genetic, same seed twice" -- "$tool" "$mesh" --skeleton "$work/s.json" -o "$work/g1.json" --search genetic --seed 3 -q
expect 0 "backbone, genetic, again" -- "$tool" "$mesh" --skeleton "$work/s.json" -o "$work/g2.json" --search genetic --seed 3 -q
# seconds differ between runs; everything else must be identical
if [ "$(grep -v '"prepare"\|"search": [0-9]\|"backbone": [0-9]\|"skeleton": [0-9]' "$work/g1.json" | md5sum)" != \
     "$(grep -v '"prepare"\|"search": [0-9]\|"backbone": [0-9]\|"skeleton": [0-9]' "$work/g2.json" | md5sum)" ]; then
  echo "FAIL determinism: two runs with the same seed differ"; fails=$((fails+1)); else passes=$((passes+1)); fi
# the report names two pairs (hands, feet) and the head on the backbone
python3 - "$work/r1.json" <<'PY' || fails=$((fails+1))
import json, sys
d = json.load(open(sys.argv[1]))
assert d["format"] == "skelsym-backbone", "format"
assert len(d["pairs"]) == 2, "expected 2 pairs, got %d" % len(d["pairs"])
for p in d["pairs"]:
    assert p["a_node"] < p["b_node"] and 0 <= p["affinity"] <= 1 and len(p["a"]) == 3
    # left/right partners: opposite sides of x = 0 (homer stands at x ~ 0), same height
    assert p["a"][0] * p["b"][0] < 0, "pair not left/right: %s" % p
    assert abs(p["a"][1] - p["b"][1]) < 0.1, "pair not at one height: %s" % p
assert len(d["self"]) == 1 and d["self"][0][1] > 0.3, "head expected on the backbone"
assert d["backbone"]["nodes"] and len(d["backbone"]["points"]) == len(d["backbone"]["nodes"])
# homer's detection is confident: nothing re-ranked, and the options name the tie-break's tolerance
assert d["confident"] is True and d["tie_broken"] is False, "homer: confident, not tie-broken"
assert d["options"]["tie_break_sigma_o"] == 0.3 and d["options"]["weak_margin"] == 0.05
assert d["options"]["star_min_branches"] == 5 and d["skeleton"]["star_junctions"] == 0, "homer has no star"
PY
# --paper turns the tie-break off
expect 0 "backbone, paper" -- "$tool" "$mesh" --skeleton "$work/s.json" -o "$work/p.json" --paper -q
python3 - "$work/p.json" <<'PY' || fails=$((fails+1))
import json, sys
d = json.load(open(sys.argv[1]))
assert d["options"]["tie_break_sigma_o"] == 0.0, "--paper keeps the tie-break"
assert d["options"]["star_min_branches"] == 0, "--paper keeps the mirror order at stars"
PY
# the octopus's arms meet at one planar star, also when its skeleton is read from a file
octopus="$data/meshes/libigl/octopus-low.mesh"
expect 0 "octopus skeleton" -- "$skeleton_tool" "$octopus" -o "$work/o.obj" --json "$work/o.json" -q
expect 0 "octopus backbone" -- "$tool" "$octopus" --skeleton "$work/o.json" -o "$work/o_r.json" -q
expect 0 "octopus backbone, paper" -- "$tool" "$octopus" --skeleton "$work/o.json" -o "$work/o_p.json" --paper -q
python3 - "$work/o_r.json" "$work/o_p.json" <<'PY' || fails=$((fails+1))
import json, sys
r, p = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert r["skeleton"]["star_junctions"] == 1, "octopus: one star expected, got %d" % r["skeleton"]["star_junctions"]
assert p["skeleton"]["star_junctions"] == 0, "--paper: no stars"
assert len(r["pairs"]) == 3 and r["confident"], "octopus: 3 pairs, confident"
PY
grep -q "^g backbone" "$work/r1.obj" && grep -q "^g pairs" "$work/r1.obj" || { echo "FAIL obj groups"; fails=$((fails+1)); }
# bad input
printf '{"format": "skelsym-skeleton", "version": 1, "nodes": [' > "$work/broken.json"
printf '{"format": "something-else"}' > "$work/other.json"
expect 1 "truncated skeleton json" -- "$tool" "$mesh" --skeleton "$work/broken.json" -o "$work/x.json"
expect 1 "not a skeleton" -- "$tool" "$mesh" --skeleton "$work/other.json" -o "$work/x.json"
expect 1 "missing skeleton" -- "$tool" "$mesh" --skeleton "$work/none.json" -o "$work/x.json"
expect 1 "missing mesh" -- "$tool" "$work/none.off" -o "$work/x.json"
[ -e "$work/x.json" ] && { echo "FAIL output written on error"; fails=$((fails+1)); }
expect 1 "output = skeleton" -- "$tool" "$mesh" --skeleton "$work/s.json" -o "$work/s.json"
expect 2 "bad search" -- "$tool" "$mesh" -o "$work/x.json" --search sideways
expect 2 "no output" -- "$tool" "$mesh"
expect 0 "--help" -- "$tool" --help
# a skeleton with a single branch has too few end nodes to pair... it has 2: ok; a loop has none
python3 - "$work/loop.json" <<'PY'
import json, sys
nodes = [{"id": i, "position": [float(i % 2), float(i // 2), 0.0], "samples": []} for i in range(4)]
json.dump({"format": "skelsym-skeleton", "version": 1, "dimension": 3, "units": "input",
           "normalization": {"offset": [0, 0, 0], "scale": 1.0}, "nodes": nodes,
           "edges": [[0, 1], [1, 3], [2, 3], [0, 2]], "has_radius": False, "has_sdf": False,
           "has_samples": False}, open(sys.argv[1], "w"))
PY
expect 1 "skeleton that is one loop (no end nodes)" -- "$tool" "$mesh" --skeleton "$work/loop.json" -o "$work/x.json"
echo "$passes passed, $fails failed"
[ "$fails" -eq 0 ]
