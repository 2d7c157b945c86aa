#!/usr/bin/env bash
# Retrains the committed model from nothing: installs Debian's PyTorch if missing, builds the
# dataset and evaluation tools, renders the training set (scene stream 1), trains on the CPU,
# exports model/drone_detector.onnx and evaluates it on held-out scenes (stream 999).
#   modules/detector/train/retrain.sh            # BUILD_DIR, WORK_DIR, IMAGES, EPOCHS to override
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
build="${BUILD_DIR:-$root/build}"
work="${WORK_DIR:-$(mktemp -d /tmp/mpcde-detector-train.XXXXXX)}"
python=/usr/bin/python3  # Debian's, where python3-torch lives (not a pyenv or venv one)

if ! "$python" -c "import torch, numpy" 2>/dev/null; then
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends \
    python3-torch python3-numpy
fi

cmake -S "$root" -B "$build" >/dev/null
cmake --build "$build" -j"${JOBS:-1}" --target mpcde-detector-dataset mpcde-detector-eval

echo "retrain: rendering the training set into $work/data"
"$build/bin/mpcde-detector-dataset" --out "$work/data" --images "${IMAGES:-4000}" --seed 1
"$python" "$here/train.py" --data "$work/data" --out "$work/drone_detector.onnx" ${EPOCHS:+--epochs "$EPOCHS"}
cp "$work/drone_detector.onnx" "$here/../model/drone_detector.onnx"
"$build/bin/mpcde-detector-eval" --images 500 --seed 999
echo "retrain: done; the training set stays in $work/data (delete it when no longer needed)"
