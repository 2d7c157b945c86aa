#!/usr/bin/env bash
# Installs mpcde's Debian 12 build and run dependencies. Idempotent: packages already present are
# skipped, so the README's commands can call it every time at no cost.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  liblcm-dev liblcm-bin liblcm-java libglib2.0-dev default-jdk-headless libjchart2d-java
  libeigen3-dev libbox2d-dev
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang libclang-rt-14-dev
  libopencv-dev libprotobuf-dev protobuf-compiler
  libzstd-dev liblz4-dev zlib1g-dev libssl-dev libwebsocketpp-dev libboost-dev
  libpcl-dev
  libceres-dev
  python3-matplotlib ffmpeg
  iproute2 procps linux-perf
  slurmctld slurmd slurm-client munge
  nodejs
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

# npm, for the tests' reference implementations (tests/mcap): Debian's package, unless a
# Node.js that brings its own npm is installed.
command -v npm > /dev/null || missing+=(npm)

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install_deps: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
