#!/usr/bin/env bash
# `mpcde-log mcap` checked by the MCAP format's reference reader (@mcap/core from npm, pinned in
# package-lock.json here): a short run's log exported with each compression reads back, through
# the index and as a stream with every CRC checked, with the same topics and per-topic message
# counts as the log itself (`mpcde-log info`), each message's JSON parsing and holding its
# schema's fields, the last message of a topic holding what `mpcde-log dump` decodes, and the
# 3-D view's messages valid under Foxglove's published schemas and drawing what the log holds.
#   mcap_reference_test.sh MPCDE MPCDE_LOG SCENARIO NPM_DIR
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
mpcde=$1
mpcde_log=$2
scenario=$3
npm_dir=$4
"$root/tools/install_npm_test_deps.sh" "$here" "$npm_dir"
cp "$here/read_mcap.mjs" "$npm_dir/"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$mpcde" run "$scenario" --set duration_s=6 --set log.maps=true --out "$work/run" > "$work/run.out" 2>&1 || fail "the run: $(tail -5 "$work/run.out")"
run_log=$work/run/run.lcmlog

"$mpcde_log" info "$run_log" > "$work/info"
# The first track list holding a track, as mpcde-log dump decodes it, to compare with the MCAP's.
"$mpcde_log" dump "$run_log" --channel 'D*/TRACKS' --field utime --field 'tracks[0].position[0]' > "$work/dump"
grep -m1 -F 'tracks[0]' "$work/dump" > "$work/tracks" || fail "no track in the run"
read -r _ probe_channel _ probe_utime _ < "$work/tracks"
probe_topic=/drone${probe_channel#D}
probe_topic=${probe_topic%/TRACKS}/TRACKS
probe_time=$(( ${probe_utime#utime=} * 1000 ))
for compression in zstd lz4 none; do
  "$mpcde_log" mcap "$run_log" -o "$work/run.mcap" --compression "$compression" --chunk-size 65536 > /dev/null
  (cd "$npm_dir" && node read_mcap.mjs "$work/run.mcap" "$probe_topic" "$probe_time") > "$work/read.json" ||
    fail "$compression: the reference reader: $(head -c 2000 "$work/read.json")"
  python3 - "$work/read.json" "$work/info" "$work/tracks" "$compression" "$root/logs/foxglove/mpcde_layout.json" <<'PY'
import json, re, sys
read = json.load(open(sys.argv[1]))
compression = sys.argv[4]
expected = {}
for line in open(sys.argv[2]):
    m = re.match(r"^(\S+/\S+)\s+(\d+)\s", line)
    if m:
        bus, channel = m.group(1).split("/", 1)
        topic = ("/drone" + bus[1:] if bus.startswith("D") else "/" + bus.lower()) + "/" + channel
        expected[topic] = int(m.group(2))
got = {topic: t["count"] for topic, t in read["topics"].items() if "lcm_channel" in t["metadata"]}
assert got == expected, f"{compression}: topics and counts {got} != {expected}"
assert read["chunks"] > 1, f"{compression}: one chunk only"
assert read["compression"] == [compression if compression != "none" else ""], read["compression"]
assert int(read["statistics"]["messageCount"]) == sum(t["count"] for t in read["topics"].values())
for topic, t in read["topics"].items():
    assert t["messageEncoding"] == "json" and t["schemaEncoding"] == "jsonschema", topic
    if "lcm_channel" in t["metadata"]:
        assert list(t["first"]["decoded"].keys()) == t["schemaProperties"], f"{topic}: fields are not the schema's"
# The 3-D view: a transform per truth message and per detection list, the obstacles as the log
# has them, a body and a camera cone per drone, a scene update per trajectory and track list.
topics = read["topics"]
drones = sorted(int(t.split("/")[1][5:]) for t in expected if t.endswith("/DETECTIONS"))
assert drones == [1, 2], drones
assert topics["/tf"]["schema"] == "foxglove.FrameTransforms"
assert topics["/tf"]["count"] == expected["/world/WORLD_TRUTH"] + sum(expected[f"/drone{d}/DETECTIONS"] for d in drones)
first_truth = topics["/tf"]["first"]["decoded"]["transforms"]
assert [t["child_frame_id"] for t in first_truth] == ["drone1", "drone2"]
truth = topics["/world/WORLD_TRUTH"]["first"]["decoded"]["drones"][0]["pose"]
assert [first_truth[0]["translation"][k] for k in "xyz"] == truth["position"]
assert [first_truth[0]["rotation"][k] for k in "wxyz"] == truth["orientation"]
obstacles = topics["/world/WORLD_OBSTACLES"]["first"]["decoded"]["obstacles"]
scene = topics["/world/scene"]
# The local map: one point cloud per map, a point per occupied cell.
import base64
for d in drones:
    cloud = topics[f"/drone{d}/map"]
    assert cloud["schema"] == "foxglove.PointCloud" and cloud["count"] == expected[f"/drone{d}/LOCAL_MAP"]
    grid = topics[f"/drone{d}/LOCAL_MAP"]["first"]["decoded"]
    occupied = sum(n for n, state in zip(grid["run_length"], grid["run_state"]) if state == 2)
    assert occupied > 0 and len(base64.b64decode(cloud["first"]["decoded"]["data"])) == 12 * occupied, (d, occupied)
# Redrawn each second of the 6 s run: the obstacles (with each WORLD_OBSTACLES), the bodies
# (one update for both) and each drone's camera cone.
seconds = 6
assert expected["/world/WORLD_OBSTACLES"] == seconds
assert scene["schema"] == "foxglove.SceneUpdate" and scene["count"] == seconds * (1 + 1 + len(drones)), scene["count"]
drawn = scene["first"]["decoded"]["entities"][0]
assert drawn["id"] == "obstacles"
assert len(drawn["cylinders"]) == sum(o["shape"] == 1 for o in obstacles)
for d in drones:
    updates = expected.get(f"/drone{d}/TRAJECTORY", 0) + expected.get(f"/drone{d}/TRACKS", 0)
    assert topics[f"/drone{d}/scene"]["count"] == updates, (d, topics[f"/drone{d}/scene"]["count"], updates)
# The probed track list as mpcde-log dump decoded it: its utime and its first track's position.
fields = dict(f.split("=", 1) for f in open(sys.argv[3]).read().split()[3:])
assert read["probe"], "the probed message is not in the MCAP file"
decoded = read["probe"]["decoded"]
assert decoded["utime"] == int(fields["utime"]), (decoded["utime"], fields["utime"])
assert decoded["tracks"][0]["position"][0] == float(fields["tracks[0].position[0]"]), "a track's position"
# The Foxglove layout: every panel placed once, every path on a topic the export writes, holding
# the field it names (drones 1 and 2 here; the layout has six).
layout = json.load(open(sys.argv[5]))
def leaves(node):
    return [node] if isinstance(node, str) else leaves(node["first"]) + leaves(node["second"])
assert sorted(leaves(layout["layout"])) == sorted(layout["configById"]), "panels placed and configured differ"
paths = [p["value"] for c in layout["configById"].values() for p in c.get("paths", [])]
paths += [c["topicPath"] for c in layout["configById"].values() if "topicPath" in c]
shown = [t for c in layout["configById"].values() for t in c.get("topics", {})]
for t in shown:
    assert t in topics or re.match(r"/drone[3-6]/", t), f"the 3D panel shows {t}, which is not written"
for p in paths:
    topic, _, field = p.partition(".")
    if re.match(r"/drone[3-6]/", topic) or re.search(r"drones\[[2-5]\]", field):
        continue  # drones this two-drone run has not
    assert topic in topics, f"layout path {p}: no topic {topic}"
    value = topics[topic]["first"]["decoded"]
    for key, index in re.findall(r"([A-Za-z_]+)(?:\[(\d+)\])?", field):
        value = value[key] if index == "" else value[key][int(index)]
PY
done
echo "mcap reference: ok"
