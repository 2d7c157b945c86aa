#!/usr/bin/env bash
# Fails when an object of an instruction-set build (mpcde_add_cpu_builds) defines a symbol that
# other files may share, other than its build's Kernels table (kernels_<build>). Such a symbol,
# an inline function or a template instance the file did not inline (std::vector's, say), is
# code in that build's instructions, and the linker keeps one copy of it for the callers of
# every build: a baseline caller on a CPU without AVX-512 would then stop at an illegal
# instruction.
#   check_shared_code.sh OBJECT...
set -euo pipefail
status=0
for object in "$@"; do
  [ -f "$object" ] || { echo "check_shared_code: no object $object" >&2; exit 2; }
  shared=$(nm -C --defined-only --extern-only "$object" | awk '{ $1 = ""; $2 = ""; sub(/^  /, ""); print }' |
           grep -Ev '(^|::)kernels_(baseline|avx2|avx512)$' || true)
  if [ -n "$shared" ]; then
    echo "check_shared_code: $object defines code other files may share:" >&2
    echo "$shared" | sed 's/^/  /' >&2
    status=1
  fi
done
[ $status = 0 ] && echo "check_shared_code: $# objects define their Kernels table alone"
exit $status
