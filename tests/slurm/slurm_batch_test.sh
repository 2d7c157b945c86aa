#!/usr/bin/env bash
# A suite run on a real single-node Slurm cluster (local_cluster.sh) through tools/slurm_batch.sh
# gives the tables the same suite gives in one local `mpcde batch`: every run once, in some shard,
# merged into one folder.
#   tests/slurm/slurm_batch_test.sh MPCDE_BIN SCENARIO_DIR
# Exit 77 (skipped) without root or Slurm's daemons; tools/mpcde setup installs them.
set -euo pipefail
mpcde=$1 scenarios=$2
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
if [ "$(id -u)" -ne 0 ] || ! command -v slurmctld > /dev/null || ! command -v munged > /dev/null; then
  echo "slurm test skipped: needs root and Debian's slurmctld, slurmd and munge"
  exit 77
fi
. "$here/local_cluster.sh"
work=$(mktemp -d /tmp/mpcde_slurm.XXXXXX)
trap 'cluster_stop; rm -rf "$work"' EXIT
cluster_start "$work/cluster" 2

# Three seeds of two scripted variants, 1 s each: six runs in three shards.
cat > "$work/suite.yaml" <<SUITE
name: slurm_tiny
scenario: $scenarios/single_open.yaml
seeds: {first: 1, count: 3}
variants:
  - {name: slow, set: [duration_s=1.0, vehicle.max_vel=0.5, pilot=scripted]}
  - {name: fast, set: [duration_s=1.0, vehicle.max_vel=2.0, pilot=scripted]}
SUITE
"$mpcde" batch "$work/suite.yaml" --cores 2 --out "$work/local" > "$work/local.log" 2>&1
"$here/../../tools/slurm_batch.sh" "$work/suite.yaml" --shards 3 --out "$work/slurm" \
  --mpcde "$mpcde" --wait

failed=0
check() {  # check WHAT CONDITION...
  local what=$1
  shift
  if "$@"; then echo "ok: $what"; else echo "FAILED: $what"; failed=$((failed + 1)); fi
}
check "the merged table is the local batch's" cmp "$work/local/table.csv" "$work/slurm/table.csv"
check "the merged runs are the local batch's" cmp "$work/local/runs.csv" "$work/slurm/runs.csv"
for i in 1 2 3; do
  n=$(find "$work/slurm/shard$i/runs" -name result.json | wc -l)
  check "shard $i ran 2 of the 6 runs" [ "$n" -eq 2 ]
done
n=$(find "$work/slurm/runs" -name result.json | wc -l)
check "the merged folder holds all 6 runs" [ "$n" -eq 6 ]
check "each array task logged" [ "$(ls "$work"/slurm/slurm-*_*.out | wc -l)" -eq 3 ]
if [ "$failed" -ne 0 ]; then
  tail -20 "$work"/slurm/slurm-*.out "$work/cluster/slurmctld.log" >&2 || true
  exit 1
fi
