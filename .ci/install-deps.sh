#!/usr/bin/env bash
# Installs the Debian packages the project builds, tests and benchmarks with.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends \
  build-essential cmake pkg-config git \
  libeigen3-dev libboost-all-dev libfcl-dev liburdfdom-dev libconsole-bridge-dev libassimp-dev \
  libompl-dev ompl-demos coinor-libipopt-dev nlohmann-json3-dev libyaml-cpp-dev libqhull-dev \
  libgtest-dev libbenchmark-dev zlib1g-dev python3 python3-matplotlib \
  clang libclang-rt-dev >/dev/null
