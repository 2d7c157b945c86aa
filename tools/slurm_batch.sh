#!/usr/bin/env bash
# Runs a suite on a Slurm cluster: one job array of N shards, each `mpcde batch --shard I/N` into
# its own folder OUT/shardI, and a merge job, after every shard has ended, that copies them into
# OUT and writes OUT's tables (sim/README.md, Shards). OUT must be on a file system every node
# sees; see docs/slurm.md for a cluster without one.
#   tools/slurm_batch.sh SUITE.yaml --shards N --out OUT [--cores C] [--mpcde BIN] [--wait]
#                        [--sbatch 'ARGS'] [BATCH ARGS: --variant GLOB, --seeds RANGE ...]
#   --cores C    runs at a time in each shard, and the CPUs each array task asks for (default 1)
#   --mpcde BIN  the mpcde binary the nodes run (default: this checkout's build/bin/mpcde)
#   --wait       return when the merge job has ended, with its exit status
#   --sbatch     more sbatch options for both jobs (partition, time limit, account)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
usage() { sed -n '2,12p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2; exit 2; }

[ $# -ge 1 ] || usage
suite=$(realpath "$1")
shift
shards="" out="" cores=1 mpcde="$root/build/bin/mpcde" wait_flag=() sbatch_extra=() batch_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --shards) shards=${2:?}; shift 2 ;;
    --out) out=${2:?}; shift 2 ;;
    --cores) cores=${2:?}; shift 2 ;;
    --mpcde) mpcde=${2:?}; shift 2 ;;
    --wait) wait_flag=(--wait); shift ;;
    --sbatch) read -r -a sbatch_extra <<< "${2:?}"; shift 2 ;;
    -h|--help) usage ;;
    *) batch_args+=("$1"); shift ;;
  esac
done
[ -f "$suite" ] || { echo "slurm_batch: no suite file $suite" >&2; exit 2; }
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || { echo "slurm_batch: --shards must be a positive integer" >&2; exit 2; }
[[ "$cores" =~ ^[1-9][0-9]*$ ]] || { echo "slurm_batch: --cores must be a positive integer" >&2; exit 2; }
[ -n "$out" ] || { echo "slurm_batch: --out is required" >&2; exit 2; }
[ -x "$mpcde" ] || { echo "slurm_batch: $mpcde is not executable (build first, or --mpcde)" >&2; exit 2; }
command -v sbatch > /dev/null || { echo "slurm_batch: sbatch not found" >&2; exit 2; }
mkdir -p "$out"
out=$(realpath "$out")

quoted_args=""
[ ${#batch_args[@]} -eq 0 ] || quoted_args=$(printf ' %q' "${batch_args[@]}")
shard_command="$(printf '%q' "$mpcde") batch $(printf '%q' "$suite") --cores $cores"
shard_command+=" --shard \${SLURM_ARRAY_TASK_ID}/$shards --out $(printf '%q' "$out")/shard\${SLURM_ARRAY_TASK_ID}$quoted_args"
array=$(sbatch --parsable --job-name=mpcde-shards --array="1-$shards" --cpus-per-task="$cores" \
  --chdir="$root" --output="$out/slurm-%A_%a.out" "${sbatch_extra[@]+"${sbatch_extra[@]}"}" \
  --wrap="$shard_command")
array=${array%%;*}

merge_command="$(printf '%q' "$mpcde") batch $(printf '%q' "$suite") --tables-only --out $(printf '%q' "$out")"
for i in $(seq 1 "$shards"); do merge_command+=" --merge $(printf '%q' "$out/shard$i")"; done
echo "slurm_batch: job array $array, $shards shards of $(basename "$suite") into $out"
merge=$(sbatch --parsable --job-name=mpcde-merge --dependency="afterany:$array" --chdir="$root" \
  --output="$out/slurm-merge-%j.out" "${wait_flag[@]+"${wait_flag[@]}"}" \
  "${sbatch_extra[@]+"${sbatch_extra[@]}"}" --wrap="$merge_command")
echo "slurm_batch: merge job ${merge%%;*}: tables in $out/table.md"
