#!/bin/sh
# Re-records the committed replay inputs (tests/replay/data/) from two short cross2 runs, then
# rewrites the references (tests/replay/references/) from replays of them. Run it after a change
# to a message type (the old logs no longer decode) or to the recorded scenario; review the diff
# of the references like any other change of behaviour.
#   tests/replay/regenerate.sh [BUILD_DIR]      (default: build)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
run=$(mktemp -d)
trap 'rm -rf "$run"' EXIT

# cross2 with the local maps logged; the depth mapper's cells are 0.2 m in an 8 m window (instead
# of 0.1 m in 10 m) so that LOCAL_MAP, at 10 Hz, fits the data budget.
#   record NAME SECONDS [--set KEY=VALUE]...
record() {
  name=$1 seconds=$2
  shift 2
  "$build/bin/mpcde" run "$root/sim/scenarios/cross2.yaml" --out "$run/$name" \
    --set log.maps=true --set modules.depth_mapper.resolution_m=0.2 \
    --set modules.depth_mapper.window_xy_m=8 --set duration_s="$seconds" "$@"
}
# Each input keeps what its modules subscribe to and what they published (for the
# replay-matches-recording tests), from the start of the run.
#   cut_log NAME DRONE SECONDS --module M... --out OUT
cut_log() {
  name=$1 drone=$2 seconds=$3
  shift 3
  "$build/bin/mpcde-replay" cut "$run/$name/run.lcmlog" --drone "$drone" --until "$seconds" "$@"
}
mkdir -p "$here/data"

# Straight for the goals (keep_right_deg=0): keeping right, the two drones pass 4.6 m apart and
# drone 2 tracks nothing; straight, they meet and drone 2 tracks drone 1 within the 12 s
# (replay.tracker.parameter_change fails on a log without tracks).
record default 12 --set modules.traj_optimizer.keep_right_deg=0
cut_log default 2 12 --module tracker --out "$here/data/tracker.lcmlog"
cut_log default 2 5 --module flight_bridge --out "$here/data/flight_bridge.lcmlog"

# At half the speed the yaw planner's safety margin grows past its threshold: drone 1 leaves
# tracking mode for exploring at about 4.2 s.
record slow 6 --set vehicle.max_vel=0.5
cut_log slow 1 6 --module yaw_planner --module traj_optimizer --out "$here/data/planners.lcmlog"

cd "$build" && MPCDE_UPDATE_REFERENCES=1 ctest -R '^replay\.' --output-on-failure
