#!/usr/bin/env bash
# mpcde-foxglove-bridge driven by Foxglove's own protocol client (@foxglove/ws-protocol from npm,
# pinned in package-lock.json here): a short run's drone 2 and world buses are played back onto
# their buses (lcm-logplayer) while the bridge serves them; the client must be advertised the
# topics of `mpcde-log mcap`, receive the played messages with their content, get valid
# Foxglove 3-D view messages, and a malformed request must get a status answer. A logger on
# drone 2's bus must record only what the player published: the bridge never publishes.
#   bridge_test.sh MPCDE MPCDE_LOG BRIDGE SCENARIO NPM_DIR
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
mpcde=$1 mpcde_log=$2 bridge=$3 scenario=$4 npm_dir=$5
"$root/tools/install_npm_test_deps.sh" "$here" "$npm_dir"
cp "$here/watch_bridge.mjs" "$npm_dir/"
work=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done; wait 2> /dev/null || true; rm -rf "$work"; }
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

base=7990 ws_port=18765
"$mpcde" run "$scenario" --set duration_s=4 --out "$work/run" > "$work/run.out" 2>&1 || fail "the run: $(tail -5 "$work/run.out")"
"$mpcde_log" extract "$work/run/run.lcmlog" --drone 2 -o "$work/drone2.lcmlog" > /dev/null
"$mpcde_log" extract "$work/run/run.lcmlog" --world -o "$work/world.lcmlog" > /dev/null
drone2="udpm://239.255.76.67:$((base + 2))?ttl=0"
world="udpm://239.255.76.67:$base?ttl=0"

lcm-logger --lcm-url="$drone2" -q -f "$work/heard.lcmlog" > /dev/null 2>&1 & pids+=($!)
"$bridge" --drones 1-2 --world --base-port "$base" --port "$ws_port" > "$work/bridge.out" 2>&1 & pids+=($!)
bridge_pid=$!
for _ in $(seq 50); do grep -q "ws://" "$work/bridge.out" && break; sleep 0.1; done
grep -q "ws://" "$work/bridge.out" || fail "the bridge did not start: $(cat "$work/bridge.out")"
(cd "$npm_dir" && node watch_bridge.mjs "ws://127.0.0.1:$ws_port" 9) > "$work/watch.json" 2> "$work/watch.err" &
watcher=$!
sleep 1.5
lcm-logplayer -l "$world" -s 2 "$work/world.lcmlog" > /dev/null 2>&1 & pids+=($!)
lcm-logplayer -l "$drone2" -s 2 "$work/drone2.lcmlog" > /dev/null 2>&1 || fail "the player"
wait "$watcher" || fail "the client: $(cat "$work/watch.err") $(head -c 3000 "$work/watch.json")"
kill -0 "$bridge_pid" || fail "the bridge ended: $(cat "$work/bridge.out")"
sleep 0.5
kill "${pids[0]}"  # the logger, so that its log is complete

"$mpcde_log" info "$work/drone2.lcmlog" > "$work/played"
"$mpcde_log" info "$work/heard.lcmlog" > "$work/heard"
python3 - "$work/watch.json" "$work/played" "$work/heard" <<'PY'
import json, re, sys
watch = json.load(open(sys.argv[1]))
def counts(path):
    return {m.group(1): int(m.group(2)) for m in (re.match(r"^(\S+)\s+(\d+)\s", l) for l in open(path)) if m and m.group(1) != "channel"}
played, heard = counts(sys.argv[2]), counts(sys.argv[3])
heard.pop("LCM_SELF_TEST", None)  # LCM's own check of a new udpm instance, not a publication
assert heard == played, f"the bus heard more or other than the player published: {heard} != {played}"
assert watch["serverInfo"]["name"] == "mpcde-foxglove-bridge"
topics = watch["topics"]
for channel, n in played.items():
    t = topics.get("/drone2/" + channel)
    assert t, f"/drone2/{channel} not advertised: {sorted(topics)}"
    assert t["schemaName"].startswith("mpcde.") and t["encoding"] == "json"
    # Subscribed on its advertisement, which its first message makes: that one passes before.
    assert n - 3 <= t["count"] <= n, f"/drone2/{channel}: {t['count']} of {n} received"
for topic, schema in [("/tf", "foxglove.FrameTransforms"), ("/world/scene", "foxglove.SceneUpdate"),
                      ("/drone2/scene", "foxglove.SceneUpdate"), ("/world/metrics", "mpcde.swarm_metrics")]:
    assert topics.get(topic, {}).get("count", 0) > 0 and topics[topic]["schemaName"] == schema, (topic, topics.get(topic))
last = topics["/drone2/ODOMETRY"]["last"]
assert int(last["timestamp"]) == last["decoded"]["utime"] * 1000
assert any(a["level"] == 2 and "malformed" in a["message"] for a in watch["answers"]), watch["answers"]
assert any("no channel 99999" in a["message"] for a in watch["answers"]), watch["answers"]
PY
echo "foxglove bridge: ok"
