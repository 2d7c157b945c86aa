#!/usr/bin/env bash
# Runs a suite on a Slurm cluster: one job array of N shards, each `mpcde batch --shard I/N` into
# its own folder OUT/shardI, and a merge job, after every shard has ended, that copies them into
# OUT and writes OUT's tables (sim/README.md, Shards; docs/slurm.md).
#   tools/slurm_batch.sh SUITE.yaml --shards N --out OUT [--cores C] [--mpcde BIN] [--wait]
#                        [--sbatch OPTION ...] [BATCH OPTIONS: --variant GLOB, --seeds RANGE ...]
#   --cores C        runs at a time in each shard, and the CPUs each array task asks for (default 1)
#   --mpcde BIN      the mpcde binary the nodes run (default: this checkout's build/bin/mpcde)
#   --wait           return when the merge job has ended: 0 if every run of the selection has a
#                    result, 1 if not
#   --sbatch OPTION  one more sbatch option for both jobs, e.g. --sbatch --partition=cpu
#                    (repeatable)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
usage() { sed -n '2,13p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2; exit 2; }

[ $# -ge 1 ] || usage
case "$1" in -h|--help) usage ;; esac
suite=$(realpath "$1")
shift
shards="" out="" cores=1 mpcde="$root/build/bin/mpcde" wait_flag=() sbatch_extra=() batch_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --shards) shards=${2:?--shards needs N}; shift 2 ;;
    --out) out=${2:?--out needs a folder}; shift 2 ;;
    --cores) cores=${2:?--cores needs C}; shift 2 ;;
    --mpcde) mpcde=${2:?--mpcde needs a binary}; shift 2 ;;
    --wait) wait_flag=(--wait); shift ;;
    --sbatch) sbatch_extra+=("${2:?--sbatch needs an option}"); shift 2 ;;
    -h|--help) usage ;;
    *) batch_args+=("$1"); shift ;;
  esac
done
[ -f "$suite" ] || { echo "slurm_batch: no suite file $suite" >&2; exit 2; }
[[ "$shards" =~ ^[1-9][0-9]{0,3}$ ]] || { echo "slurm_batch: --shards must be 1 to 9999" >&2; exit 2; }
[[ "$cores" =~ ^[1-9][0-9]{0,2}$ ]] || { echo "slurm_batch: --cores must be 1 to 999" >&2; exit 2; }
[ -n "$out" ] || { echo "slurm_batch: --out is required" >&2; exit 2; }
[ -x "$mpcde" ] || { echo "slurm_batch: $mpcde is not executable (build first, or --mpcde)" >&2; exit 2; }
command -v sbatch > /dev/null || { echo "slurm_batch: sbatch not found" >&2; exit 2; }
mpcde=$(realpath "$mpcde")
mkdir -p "$out"
out=$(realpath "$out")

# The jobs are bash scripts written here, so the arguments reach mpcde as given (no /bin/sh
# quoting), and kept beside the results as a record of what ran.
quoted_args=""
[ ${#batch_args[@]} -eq 0 ] || quoted_args=$(printf ' %q' "${batch_args[@]}")
{
  echo '#!/bin/bash'
  echo "exec $(printf '%q' "$mpcde") batch $(printf '%q' "$suite") --cores $cores \\"
  echo "  --shard \"\$SLURM_ARRAY_TASK_ID/$shards\" --out $(printf '%q' "$out")/shard\"\$SLURM_ARRAY_TASK_ID\"$quoted_args"
} > "$out/shard_job.sh"
{
  echo '#!/bin/bash'
  printf 'exec %q batch %q --tables-only --out %q' "$mpcde" "$suite" "$out"
  for i in $(seq 1 "$shards"); do printf ' --merge %q' "$out/shard$i"; done
  echo "$quoted_args"
} > "$out/merge_job.sh"

array=$(sbatch --parsable --job-name=mpcde-shards --array="1-$shards" --cpus-per-task="$cores" \
  --chdir="$root" --output="$out/slurm-%A_%a.out" "${sbatch_extra[@]+"${sbatch_extra[@]}"}" \
  "$out/shard_job.sh")
array=${array%%;*}
echo "slurm_batch: job array $array, $shards shards of $(basename "$suite") into $out"
status=0
merge=$(sbatch --parsable --job-name=mpcde-merge --dependency="afterany:$array" --chdir="$root" \
  --output="$out/slurm-merge-%j.out" "${wait_flag[@]+"${wait_flag[@]}"}" \
  "${sbatch_extra[@]+"${sbatch_extra[@]}"}" "$out/merge_job.sh") || status=$?
echo "slurm_batch: merge job ${merge%%;*}: tables in $out/table.md"
[ "$status" -eq 0 ] || echo "slurm_batch: the merge job ended with status $status (see $out/slurm-merge-*.out)" >&2
exit "$status"
