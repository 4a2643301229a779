#!/usr/bin/env bash
# End-to-end checks of skelsym-symmetrize: the whole chain on a real model, the output keeps
# the input's vertices and faces, the report's symmetric map, given skeleton and backbone,
# exit codes for bad input (never a signal), no output on failure, inputs never overwritten,
# determinism across processes; copy mode (report, vertex map, closed output, --from).
set -u
skeleton_tool=$1; backbone_tool=$2; tool=$3; data=$4
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
source "$(dirname "$0")/cli_common.sh"
export PYTHONPATH="$(cd "$(dirname "$0")" && pwd)${PYTHONPATH:+:$PYTHONPATH}"  # off_mesh.py
mesh="$data/meshes/cgal/homer.off"
expect 0 "--help" -- "$tool" --help
expect 0 "symmetrize (whole chain)" -- "$tool" "$mesh" -o "$work/out1.off" --report "$work/r1.json" --skeleton-out "$work/sym.json" -q
expect 0 "symmetrize again" -- "$tool" "$mesh" -o "$work/out2.off" --report "$work/r2.json" -q
cmp -s "$work/out1.off" "$work/out2.off" && passes=$((passes+1)) || { echo "FAIL determinism: outputs differ"; fails=$((fails+1)); }
[ -s "$work/sym.obj" ] && passes=$((passes+1)) || { echo "FAIL --skeleton-out wrote no OBJ beside the JSON"; fails=$((fails+1)); }
python3 - "$mesh" "$work/out1.off" "$work/r1.json" <<'PY' || fails=$((fails+1))
import json, sys
from off_mesh import off
vi, fi = off(sys.argv[1]); vo, fo = off(sys.argv[2])
assert len(vi) == len(vo), "vertex count changed"
assert fi == fo, "face list changed"
moved = sum(1 for a, b in zip(vi, vo) if a != b)
assert moved > len(vi) // 2, "symmetrization moved only %d of %d vertices" % (moved, len(vi))
d = json.load(open(sys.argv[3]))
assert d["format"] == "skelsym-symmetrize" and d["mode"] == "average"
m = d["symmetric_map"]
assert len(m) == len(vi) and all(0 <= x < len(m) for x in m), "symmetric map size/range"
bad = sum(1 for i, x in enumerate(m) if m[x] != i)
assert bad <= 0.05 * len(m), "symmetric map is not an involution on %d of %d" % (bad, len(m))
assert len(d["pairs"]) == 2, "expected hands and feet"
for p in d["pairs"]:
    assert len(p["length_before"]) == 2 and len(p["length_after"]) == 2
assert "symmetrize" in d["seconds"] and "skeleton" in d["seconds"]
assert d["removed_segments"] == [] and d["vertex_map"] is None, "homer has no unused segment to remove"
assert d["options"]["remove_unused"] is True
PY
# given skeleton and backbone
expect 0 "skeleton" -- "$skeleton_tool" "$mesh" -o "$work/s.obj" --json "$work/s.json" -q
expect 0 "backbone" -- "$backbone_tool" "$mesh" --skeleton "$work/s.json" -o "$work/b.json" -q
expect 0 "symmetrize with skeleton and backbone" -- "$tool" "$mesh" --skeleton "$work/s.json" --backbone "$work/b.json" -o "$work/out3.obj" -q
expect 1 "--backbone without --skeleton" -- "$tool" "$mesh" --backbone "$work/b.json" -o "$work/x.off"
# A skeleton with a loop (two end nodes joined): symmetrized on the shortest paths, and the
# backbone detection's warning is on stderr and in the report, in both modes.
python3 - "$work" <<'PY' && passes=$((passes+1)) || fails=$((fails+1))
import json, os, sys
d = json.load(open(os.path.join(sys.argv[1], "s.json")))
ends = d["end_nodes"]
for k in ("end_nodes", "junctions", "branches", "loops"):
    d.pop(k, None)
d["edges"].append(sorted([ends[0], ends[1]]))
json.dump(d, open(os.path.join(sys.argv[1], "loop.json"), "w"))
PY
for m in average copy; do
  expect 0 "looped skeleton, $m mode" -- "$tool" "$mesh" --skeleton "$work/loop.json" -o "$work/loop.off" --mode "$m" --report "$work/loop.json.r"
  grep -q "warning: backbone: the skeleton has 1 loop" "$work/err.txt" && passes=$((passes+1)) || { echo "FAIL $m mode: no loop warning on stderr"; fails=$((fails+1)); }
  python3 -c 'import json, sys; w = json.load(open(sys.argv[1]))["warnings"]; assert any(x.startswith("backbone: the skeleton has 1 loop") for x in w), w' "$work/loop.json.r" && passes=$((passes+1)) || { echo "FAIL $m mode: no loop warning in the report"; fails=$((fails+1)); }
done
# The same warning when the backbone comes from skelsym-backbone's report.
expect 0 "backbone of the looped skeleton" -- "$backbone_tool" "$mesh" --skeleton "$work/loop.json" -o "$work/loopb.json" -q
expect 0 "looped skeleton, backbone given" -- "$tool" "$mesh" --skeleton "$work/loop.json" --backbone "$work/loopb.json" -o "$work/loop.off"
grep -q "warning: backbone: the skeleton has 1 loop" "$work/err.txt" && passes=$((passes+1)) || { echo "FAIL backbone given: no loop warning on stderr"; fails=$((fails+1)); }
# a backbone report of another skeleton
expect 0 "skeleton of another mesh" -- "$skeleton_tool" "$data/meshes/tosca_5k/david0.off" -o "$work/d.obj" --json "$work/d.json" -q
expect 1 "backbone report does not fit" -- "$tool" "$data/meshes/tosca_5k/david0.off" --skeleton "$work/d.json" --backbone "$work/b.json" -o "$work/x.off"
expect 1 "skeleton of another mesh" -- "$tool" "$data/meshes/tosca_5k/david0.off" --skeleton "$work/s.json" -o "$work/x.off"
expect 1 "skeleton of a larger mesh" -- "$tool" "$mesh" --skeleton "$work/d.json" -o "$work/x.off"
# bad input, nothing written
expect 1 "missing mesh" -- "$tool" "$work/none.off" -o "$work/x.off"
printf 'OFF\n3 1 0\n0 0 0\n1 0 0\n' > "$work/trunc.off"
expect 1 "truncated mesh" -- "$tool" "$work/trunc.off" -o "$work/x.off"
printf 'OFF\n4 2 0\n0 0 0\nnan 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 2 3\n' > "$work/nan.off"
expect 1 "NaN coordinates" -- "$tool" "$work/nan.off" -o "$work/x.off"
printf 'solid\n' > "$work/m.xyz"
expect 1 "unknown format" -- "$tool" "$work/m.xyz" -o "$work/x.off"
expect 1 "unknown output format" -- "$tool" "$mesh" -o "$work/x.abc"
[ -e "$work/x.off" ] && { echo "FAIL output written on error"; fails=$((fails+1)); }
cp "$mesh" "$work/in.off"; before=$(md5sum < "$work/in.off")
expect 1 "output = input" -- "$tool" "$work/in.off" -o "$work/in.off"
[ "$(md5sum < "$work/in.off")" = "$before" ] && passes=$((passes+1)) || { echo "FAIL input overwritten"; fails=$((fails+1)); }
# copy mode: runs, the report carries the copies and the old -> new vertex map
expect 0 "copy mode" -- "$tool" "$mesh" -o "$work/copy1.off" --mode copy --from left --report "$work/c1.json" -q
expect 0 "copy mode again" -- "$tool" "$mesh" -o "$work/copy2.off" --mode copy --from left -q
cmp -s "$work/copy1.off" "$work/copy2.off" && passes=$((passes+1)) || { echo "FAIL copy determinism: outputs differ"; fails=$((fails+1)); }
python3 - "$mesh" "$work/copy1.off" "$work/c1.json" <<'PY' || fails=$((fails+1))
import json, sys
from off_mesh import off
vi, fi = off(sys.argv[1]); vo, fo = off(sys.argv[2])
d = json.load(open(sys.argv[3]))
assert d["mode"] == "copy" and d["options"]["from"] == "left"
assert d["vertices"] == {"input": len(vi), "output": len(vo)}
m = d["vertex_map_old_to_new"]
assert len(m) == len(vi) and all(-1 <= x < len(vo) for x in m), "vertex map size/range"
kept = [(i, x) for i, x in enumerate(m) if x >= 0]
assert 0 < len(kept) < len(vi), "copy mode should remove the replaced limbs' vertices"
# kept vertices are where they were (OFF text round-trips to within print precision)
assert all(max(abs(a - b) for a, b in zip(vi[i], vo[x])) <= 1e-5 * (1 + max(map(abs, vi[i]))) for i, x in kept)
assert len(set(x for _, x in kept)) == len(kept), "two input vertices map to one output vertex"
assert len(d["copied"]) >= 1 and all(c["source_side"] == "left" for c in d["copied"] if c["kind"] == "copy")
s = d["symmetric_map"]
assert len(s) == len(vo) and all(s[s[i]] == i for i in range(len(s)))
# every edge is shared by exactly two faces with opposite directions: closed, oriented
from collections import Counter
e = Counter((a, b) for f in fo for a, b in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0])))
assert all(c == 1 and e[(b, a)] == 1 for (a, b), c in e.items()), "output not closed and oriented"
PY
expect 2 "--from bad value" -- "$tool" "$mesh" -o "$work/x.off" --mode copy --from up
expect 1 "--from without copy mode" -- "$tool" "$mesh" -o "$work/x.off" --from left
expect 1 "--no-repair without copy mode" -- "$tool" "$mesh" -o "$work/x.off" --no-repair
# A self-intersecting input (CGAL camel, 20 face pairs) is repaired before copying, and the
# report says so; with --no-repair nothing can be copied on it.
expect 0 "copy mode, self-intersecting input" -- "$tool" "$data/meshes/cgal/camel.off" -o "$work/camel.off" --mode copy --report "$work/cc.json" -q
expect 0 "copy mode --no-repair" -- "$tool" "$data/meshes/cgal/camel.off" -o "$work/camel0.off" --mode copy --no-repair --report "$work/cc0.json" -q
python3 - "$work/cc.json" "$work/cc0.json" <<'PY' || fails=$((fails+1))
import json, sys
d, d0 = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert d["options"]["repair_self_intersections"] is True and d0["options"]["repair_self_intersections"] is False
assert d["seconds"]["repair"] > 0 and d0["seconds"]["repair"] == 0
assert d["seconds"]["repair"] <= d["seconds"]["symmetrize"]
assert sum("repaired there first" in w for w in d["warnings"]) == 1, d["warnings"]
assert len(d["copied"]) >= 1 and len(d0["copied"]) == 0
assert d0["vertices"]["input"] == d0["vertices"]["output"]
assert sum(x < 0 for x in d["vertex_map_old_to_new"]) < d["vertices"]["input"] // 10
PY
expect 1 "--skeleton-out in copy mode" -- "$tool" "$mesh" -o "$work/x.off" --mode copy --skeleton-out "$work/s2.json"
[ -e "$work/x.off" ] && { echo "FAIL output written on a copy-mode error"; fails=$((fails+1)); }
# Extrinsic straightening and the gradual sequence.
expect 0 "--extrinsic --steps 3" -- "$tool" "$mesh" -o "$work/ext.off" --extrinsic --steps 3 --report "$work/e.json" -q
python3 - "$mesh" "$work" <<'PY' && passes=$((passes+1)) || fails=$((fails+1))
import json, os, sys
from off_mesh import off
mesh, work = sys.argv[1], sys.argv[2]
def verts(path): return off(path)[0]
steps = [verts(os.path.join(work, "ext.step%d.off" % k)) for k in (1, 2, 3)]
vin, vout = verts(mesh), verts(os.path.join(work, "ext.off"))
assert all(len(s) == len(vin) for s in steps), "a step lost vertices"
def dist(a, b): return sum(sum((x - y) ** 2 for x, y in zip(p, q)) ** 0.5 for p, q in zip(a, b))
# The sequence goes from the input to the result: each step is farther from the input.
d = [dist(vin, s) for s in steps] + [dist(vin, vout)]
assert d[0] > 0 and all(d[k] < d[k + 1] for k in range(3)), "steps are not gradual: %s" % d
e = json.load(open(os.path.join(work, "e.json")))["extrinsic"]
assert e["mirror_error_after"] < e["mirror_error_before"], e
assert abs(sum(x * x for x in e["plane"]["normal"]) - 1) < 1e-9
PY
# The summary says when the skeleton was contracted on a decimated proxy, and only then.
expect 0 "symmetrize on a proxy skeleton" -- "$tool" "$mesh" -o "$work/px.off" --proxy-above-faces 1 --proxy-faces 4000
grep -q "seconds: skeleton [0-9.]* (proxy)," "$work/out.txt" && passes=$((passes+1)) || { echo "FAIL the summary does not say proxy"; fails=$((fails+1)); }
grep -q "map involution violation [0-9.]*%, far partners [0-9.]*% |" "$work/out.txt" && passes=$((passes+1)) || { echo "FAIL the summary does not give the map's far partners"; fails=$((fails+1)); }
expect 0 "symmetrize on the full mesh" -- "$tool" "$mesh" -o "$work/fm.off" --proxy-above-faces 0
grep -q "(proxy)" "$work/out.txt" && { echo "FAIL the summary says proxy for the full mesh"; fails=$((fails+1)); } || passes=$((passes+1))
# The map's geodesic refinement changes the reported map, not the mesh.
expect 0 "--refine-map" -- "$tool" "$mesh" -o "$work/rm.off" --report "$work/rm.json" --refine-map -q
cmp -s "$work/rm.off" "$work/out1.off" && passes=$((passes+1)) || { echo "FAIL --refine-map changed the mesh"; fails=$((fails+1)); }
python3 - "$work" <<'PY' && passes=$((passes+1)) || fails=$((fails+1))
import json, os, sys
d = json.load(open(os.path.join(sys.argv[1], "rm.json")))
m = d["map_refinement"]
assert 0 < m["landmarks_kept"] <= m["landmarks_sampled"], m
assert d["seconds"]["map_refinement"] > 0 and d["involution_violation"] <= 0.05, d["involution_violation"]
s = d["symmetric_map"]
assert all(0 <= x < len(s) for x in s)
assert "map_refinement" not in json.load(open(os.path.join(sys.argv[1], "r1.json")))
PY
# Plausible pairs only: the same mesh, no more far partners than the default map has.
expect 0 "--plausible-map" -- "$tool" "$mesh" -o "$work/pm.off" --report "$work/pm.json" --plausible-map -q
cmp -s "$work/pm.off" "$work/out1.off" && passes=$((passes+1)) || { echo "FAIL --plausible-map changed the mesh"; fails=$((fails+1)); }
python3 - "$work" <<'PY' && passes=$((passes+1)) || fails=$((fails+1))
import json, os, sys
p = json.load(open(os.path.join(sys.argv[1], "pm.json")))
d = json.load(open(os.path.join(sys.argv[1], "r1.json")))
assert 0 <= p["implausible_partners"] <= d["implausible_partners"] <= 1, (p["implausible_partners"], d["implausible_partners"])
assert len(p["symmetric_map"]) == len(d["symmetric_map"])
PY
# A full involution asked for: the same mesh, every vertex (but one, when their count is odd) mutual.
expect 0 "--max-involution-violation 0" -- "$tool" "$mesh" -o "$work/iv.off" --report "$work/iv.json" --max-involution-violation 0 -q
cmp -s "$work/iv.off" "$work/out1.off" && passes=$((passes+1)) || { echo "FAIL --max-involution-violation changed the mesh"; fails=$((fails+1)); }
python3 - "$work" <<'PY' && passes=$((passes+1)) || fails=$((fails+1))
import json, os, sys
p = json.load(open(os.path.join(sys.argv[1], "iv.json")))
d = json.load(open(os.path.join(sys.argv[1], "r1.json")))
s = p["symmetric_map"]
bad = sum(1 for i, j in enumerate(s) if s[j] != i)
assert bad <= 1 and abs(p["involution_violation"] - bad / len(s)) < 1e-12, (bad, p["involution_violation"])
assert p["options"]["max_involution_violation"] == 0 and d["options"]["max_involution_violation"] == 0.05, d["options"]
assert d["involution_violation"] <= 0.05 and p["options"]["plausible_map"] is False
PY
# Far pairs kept as they are: the same mesh, no more vertices without a mutual partner than by
# default, and the report's options say so.
expect 0 "--far-pair-release 0" -- "$tool" "$mesh" -o "$work/fr.off" --report "$work/fr.json" --far-pair-release 0 -q
cmp -s "$work/fr.off" "$work/out1.off" && passes=$((passes+1)) || { echo "FAIL --far-pair-release changed the mesh"; fails=$((fails+1)); }
python3 - "$work" <<'PY' && passes=$((passes+1)) || fails=$((fails+1))
import json, os, sys
p = json.load(open(os.path.join(sys.argv[1], "fr.json")))
d = json.load(open(os.path.join(sys.argv[1], "r1.json")))
assert p["options"]["far_pair_release"] == 0 and d["options"]["far_pair_release"] == 0.03, d["options"]
assert d["options"]["pair_swap_rounds"] == 2 and d["options"]["far_pair_edges"] == 2, d["options"]
assert d["options"]["body_plane_limb_root_bands"] == 4, d["options"]
assert d["options"]["chain_end_fit_ratio"] == 0.9 and d["options"]["chain_end_start_shift"] == 0.5, d["options"]
assert p["involution_violation"] <= d["involution_violation"] <= 0.05, (p["involution_violation"], d["involution_violation"])
PY
expect 1 "--far-pair-release in copy mode" -- "$tool" "$mesh" -o "$work/x.off" --mode copy --far-pair-release 0
expect 2 "--far-pair-release above 1" -- "$tool" "$mesh" -o "$work/x.off" --far-pair-release 2
expect 1 "--max-involution-violation in copy mode" -- "$tool" "$mesh" -o "$work/x.off" --mode copy --max-involution-violation 0
expect 2 "--max-involution-violation above 1" -- "$tool" "$mesh" -o "$work/x.off" --max-involution-violation 1.5
expect 2 "--max-involution-violation negative" -- "$tool" "$mesh" -o "$work/x.off" --max-involution-violation -0.1
expect 1 "--central-branch-ratio in copy mode" -- "$tool" "$mesh" -o "$work/x.off" --mode copy --central-branch-ratio 0
expect 2 "--central-branch-ratio negative" -- "$tool" "$mesh" -o "$work/x.off" --central-branch-ratio -1
python3 -c 'import json, sys; d = json.load(open(sys.argv[1])); assert d["central_branches"] >= 0 and d["mirrored_branches"] >= 0 and d["options"]["central_branch_ratio"] == 0.3, d["options"]' "$work/r1.json" && passes=$((passes+1)) || { echo "FAIL report: central_branches / central_branch_ratio"; fails=$((fails+1)); }
expect 1 "--plausible-map in copy mode" -- "$tool" "$mesh" -o "$work/x.off" --mode copy --plausible-map
expect 1 "--refine-map in copy mode" -- "$tool" "$mesh" -o "$work/x.off" --mode copy --refine-map
expect 1 "--extrinsic in copy mode" -- "$tool" "$mesh" -o "$work/x.off" --mode copy --extrinsic
expect 2 "--steps negative" -- "$tool" "$mesh" -o "$work/x.off" --steps -1
expect 2 "bad mode" -- "$tool" "$mesh" -o "$work/x.off" --mode sideways
expect 2 "no output" -- "$tool" "$mesh"
echo "$passes passed, $fails failed"
[ "$fails" -eq 0 ]
