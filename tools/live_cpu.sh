#!/usr/bin/env bash
# What the onboard stack costs, live: the CPU time of each module process of one live run, in
# cores per drone per second of flight (issue 22's figures).
#   tools/live_cpu.sh [SCENARIO] [OUT] [-- mpcde run options...]
# Runs `mpcde run SCENARIO --realtime` (default sim/scenarios/cross2.yaml, into OUT, default
# out/live_cpu), reads every mpcde-* process's user and system time from /proc five times a
# second (the last reading of a process before it ends counts), and prints each module's share
# and the groups: mapping and planning (depth mapper, yaw planner, optimiser, flight bridge),
# perception (detector, tracker) and the whole stack (every module process and the deputies).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
scenario=${1:-$root/sim/scenarios/cross2.yaml}
[ $# -gt 0 ] && shift
out=out/live_cpu
if [ $# -gt 0 ] && [ "$1" != "--" ]; then
  out=$1
  shift
fi
[ $# -gt 0 ] && [ "$1" = "--" ] && shift
mpcde=${MPCDE_BIN:-$root/build/bin/mpcde}
rm -rf "$out"
mkdir -p "$out"
"$mpcde" run "$scenario" --realtime --out "$out/run" "$@" >"$out/run.txt" 2>&1 &
run=$!
declare -A name ticks
while kill -0 "$run" 2>/dev/null; do
  for dir in /proc/[0-9]*; do
    pid=${dir#/proc/}
    if [ -z "${name[$pid]:-}" ]; then
      # argv[0]'s file name: /proc's comm cuts names at 15 characters.
      exe=$( { tr '\0' '\n' <"$dir/cmdline"; } 2>/dev/null | head -n 1) || continue
      exe=${exe##*/}
      case $exe in mpcde-*) name[$pid]=$exe ;; *) name[$pid]=- ;; esac
    fi
    [ "${name[$pid]}" = - ] && continue
    stat=$(cat "$dir/stat" 2>/dev/null) || continue
    read -r -a fields <<<"${stat##*) }"
    ticks[$pid]=$((fields[11] + fields[12]))  # utime, stime
  done
  sleep 0.2
done
wait "$run" || { echo "live_cpu: the run failed; the end of $out/run.txt:" >&2; tail -n 20 "$out/run.txt" >&2; exit 1; }
read -r drones seconds < <(grep -o '"sim_time_s": *[0-9.]*\|"id": *[0-9]*' "$out/run/result.json" |
  awk -F: '/id/ {n++} /sim_time_s/ {t = $2} END {print n, t}')
for pid in "${!ticks[@]}"; do echo "${name[$pid]} ${ticks[$pid]}"; done |
  awk -v hz="$(getconf CLK_TCK)" -v drones="$drones" -v seconds="$seconds" '
    { by[$1] += $2 }
    END {
      per = 1 / (hz * drones * seconds)
      printf "%d drones, %.1f s of flight; core per drone per second of flight\n", drones, seconds
      for (m in by) printf "  %-22s %.4f\n", m, by[m] * per | "sort"
      close("sort")
      split("mpcde-depth-mapper mpcde-yaw-planner mpcde-traj-optimizer mpcde-flight-bridge", mp, " ")
      split("mpcde-detector mpcde-tracker", pe, " ")
      for (i in mp) planning += by[mp[i]]
      for (i in pe) perception += by[pe[i]]
      for (m in by) if (m != "mpcde-procman") whole += by[m]
      printf "mapping and planning     %.4f\nperception               %.4f\nwhole onboard stack      %.4f\n",
             planning * per, perception * per, whole * per
    }' | tee "$out/live_cpu.txt"
