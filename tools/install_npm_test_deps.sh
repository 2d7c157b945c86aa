#!/usr/bin/env bash
# Installs the npm packages of a test's reference implementation, exactly as its lock file pins
# them, into a folder of the build (never the source tree):
#   tools/install_npm_test_deps.sh SOURCE_DIR DEST_DIR
# SOURCE_DIR holds package.json and package-lock.json; DEST_DIR gets them and node_modules/.
# Idempotent: nothing is done when DEST_DIR already holds this lock file's install. Packages'
# install scripts are not run. Exits 77 (a skipped test) when npm or the registry is not there.
set -euo pipefail
source_dir=$1
dest=$2
command -v npm > /dev/null || { echo "install_npm_test_deps: no npm (tools/install_deps.sh installs it)" >&2; exit 77; }
mkdir -p "$dest"
stamp=$dest/.installed-lock
if [ -f "$stamp" ] && cmp -s "$stamp" "$source_dir/package-lock.json" && [ -d "$dest/node_modules" ]; then
  exit 0
fi
cp "$source_dir/package.json" "$source_dir/package-lock.json" "$dest/"
if ! (cd "$dest" && npm ci --ignore-scripts --no-audit --no-fund --loglevel=error > npm.log 2>&1); then
  echo "install_npm_test_deps: npm ci failed in $dest (the registry unreachable?):" >&2
  tail -5 "$dest/npm.log" >&2
  exit 77
fi
cp "$source_dir/package-lock.json" "$stamp"
