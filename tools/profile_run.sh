#!/usr/bin/env bash
# Where a run spends its CPU time: samples one `mpcde run` with Debian's perf and prints the
# share of each part of the pipeline (issue 22's profile table).
#   tools/profile_run.sh SCENARIO [OUT] [-- mpcde run options...]
# OUT (default out/profile) keeps the run, perf.data, the run's output (run.txt) and the table
# (profile.md); options of `mpcde run` (--seed, --set) go after `--`.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
scenario=${1:?usage: tools/profile_run.sh SCENARIO [OUT] [-- RUN OPTIONS]}
shift
out=out/profile
if [ $# -gt 0 ] && [ "$1" != "--" ]; then
  case $1 in -*) echo "profile_run: run options go after --: $1" >&2; exit 2 ;; esac
  out=$1
  shift
fi
[ $# -gt 0 ] && [ "$1" = "--" ] && shift
mpcde=${MPCDE_BIN:-$root/build/bin/mpcde}
command -v perf >/dev/null || { echo "profile_run: perf is missing (tools/install_deps.sh installs linux-perf)" >&2; exit 1; }
mkdir -p "$out"
# Sampling needs the kernel's leave; as root it has it.
if ! perf record -q -F 249 -o "$out/perf.data" "$mpcde" run "$scenario" --out "$out/run" "$@" \
    >"$out/run.txt" 2>&1; then
  echo "profile_run: the profiled run failed; the end of $out/run.txt:" >&2
  tail -n 20 "$out/run.txt" >&2
  exit 1
fi
perf report -i "$out/perf.data" --sort dso,sym --stdio 2>/dev/null | awk '
  # The part of the pipeline a sampled symbol belongs to; the first rule that matches.
  function part(dso, sym) {
    if (dso ~ /opencv_dnn/) return "detector: OpenCV DNN";
    if (sym ~ /detector::/) return "detector: portable engine, boxes";
    if (sym ~ /GuidePathSearch/) return "optimiser: guide path A*";
    if (sym ~ /distance_transform|local_map::.*transform_|solve_run|solve_columns|signed_distance_field/) return "distance transforms (optimiser)";
    if (sym ~ /WorkerPool/) return "simulator: worker pool";
    if (sym ~ /CameraRenderer|sim::|value_noise/) return "simulator: camera rendering and raycasts";
    if (sym ~ /depth_mapper|OccupancyWindow|voxel/ || dso ~ /pcl/) return "mapper: depth integration, voxel filter";
    if (sym ~ /LocalMap::|Field::/) return "map lookups (interpolation, cell states)";
    if (sym ~ /yaw_planner/) return "yaw planner";
    if (sym ~ /traj_optimizer|minco|lbfgs/) return "optimiser: MINCO cost, solver, check";
    if (sym ~ /tracker/) return "tracker";
    if (sym ~ /encode|decode/ || dso ~ /liblcm/) return "LCM encode, decode";
    if (dso ~ /opencv/) return "OpenCV other";
    if (dso ~ /^(libc|libm|libstdc|\[kernel)/) return "libc, libm, kernel";
    return "other";
  }
  /^#/ || !/%/ { next }
  # "  26.70%  mpcde  [.] mpcde::...": the share, the object, the symbol after its [.] or [k] tag.
  {
    pct = $1; sub(/%/, "", pct); dso = $2
    sym = match($0, /\[[.k]\] /) ? substr($0, RSTART + RLENGTH) : ""
    share[part(dso, sym)] += pct
  }
  END {
    print "| part | share of samples |"; print "|---|---|"; fflush()
    sorter = "LC_ALL=C sort -t\"|\" -k3 -nr"
    for (p in share) printf "| %s | %.1f %% |\n", p, share[p] | sorter
    close(sorter)
  }' | tee "$out/profile.md"
grep "real-time factor" "$out/run.txt" | tail -1 || true
