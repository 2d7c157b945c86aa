#!/usr/bin/env bash
# The MAVLink codec cross-checked against node-mavlink (pinned in package-lock.json here).
#   cross_check.sh CODEC_CHECK NPM_DIR
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
"$root/tools/install_npm_test_deps.sh" "$here" "$2"
cp "$here/cross_check.mjs" "$2/"
cd "$2" && node cross_check.mjs "$1"
