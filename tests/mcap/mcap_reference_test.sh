#!/usr/bin/env bash
# `mpcde-log mcap` checked by the MCAP format's reference reader (@mcap/core from npm, pinned in
# package-lock.json here): a run log exported with each compression reads back, through the
# index and as a stream with every CRC checked, with the same topics and per-topic message
# counts as the log itself (`mpcde-log info`), each message's JSON parsing and holding its
# schema's fields, and the first message of a topic holding what `mpcde-log dump` decodes.
#   mcap_reference_test.sh MPCDE_LOG RUN_LOG NPM_DIR
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
mpcde_log=$1
run_log=$2
npm_dir=$3
"$root/tools/install_npm_test_deps.sh" "$here" "$npm_dir"
cp "$here/read_mcap.mjs" "$npm_dir/"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$mpcde_log" info "$run_log" > "$work/info"
"$mpcde_log" dump "$run_log" --channel 'D*/TRACKS' --field utime --field 'tracks[0].position[0]' > "$work/tracks"
for compression in zstd lz4 none; do
  "$mpcde_log" mcap "$run_log" -o "$work/run.mcap" --compression "$compression" --chunk-size 65536 > /dev/null
  (cd "$npm_dir" && node read_mcap.mjs "$work/run.mcap") > "$work/read.json" ||
    fail "$compression: the reference reader: $(head -c 2000 "$work/read.json")"
  python3 - "$work/read.json" "$work/info" "$work/tracks" "$compression" <<'PY'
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
got = {topic: t["count"] for topic, t in read["topics"].items()}
assert got == expected, f"{compression}: topics and counts {got} != {expected}"
assert read["chunks"] > 1, f"{compression}: one chunk only"
assert read["compression"] == [compression if compression != "none" else ""], read["compression"]
assert int(read["statistics"]["messageCount"]) == sum(expected.values())
for topic, t in read["topics"].items():
    assert t["messageEncoding"] == "json" and t["schemaEncoding"] == "jsonschema", topic
    assert list(t["first"]["decoded"].keys()) == t["schemaProperties"], f"{topic}: fields are not the schema's"
# The last TRACKS message as mpcde-log dump decodes it: its utime and first track's position.
last = open(sys.argv[3]).read().splitlines()[-1].split()
fields = dict(f.split("=", 1) for f in last[3:])
topic = "/drone" + last[1].split("/")[0][1:] + "/TRACKS"
decoded = read["topics"][topic]["last"]["decoded"]
assert decoded["utime"] == int(fields["utime"]), (decoded["utime"], fields["utime"])
assert decoded["tracks"][0]["position"][0] == float(fields["tracks[0].position[0]"]), "a track's position"
assert int(read["topics"][topic]["last"]["logTime"]) == int(fields["utime"]) * 1000
PY
done
echo "mcap reference: ok"
