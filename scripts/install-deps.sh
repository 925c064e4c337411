#!/usr/bin/env bash
# Installs, from Debian bookworm's archive, exactly what wingman's build, tests and demo need.
# Idempotent: when every package is already installed it does nothing (no apt-get update).
# Usage: scripts/install-deps.sh            (as root, or with sudo on PATH)
set -euo pipefail

packages=(
  # toolchain
  g++ cmake make ninja-build pkg-config
  # libraries: graphs, CLI, linear algebra and control numerics, scenario files, JSON
  libboost-graph-dev libcli11-dev libeigen3-dev libslicot-dev liblapack-dev
  libyaml-cpp-dev nlohmann-json3-dev
  # DDS (Fast DDS 2.9 and its IDL compiler), logging
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools libspdlog-dev
  # tests, benchmarks, fuzzing (clang's libFuzzer runtime)
  libgtest-dev libgmock-dev libbenchmark-dev clang libclang-rt-14-dev
  # drawing topologies, figures; bc for bench/formation.sh
  graphviz gnuplot-nox bc
  # containers (tests/container_test.cpp): podman with runc, podman-compose, and debootstrap for
  # the base image (no registry is reachable from CI)
  podman runc podman-compose debootstrap
  # the dashboard (web/): Node and npm fetch its front-end libraries at build time (npm ci);
  # tests/web_test.cpp drives Debian's chromium with puppeteer-core
  nodejs chromium
)
# npm: Debian's package, unless an npm is already there (NodeSource's nodejs carries its own and
# conflicts with Debian's npm package).
if ! command -v npm >/dev/null 2>&1; then packages+=(npm); fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q '^install ok installed$'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then sudo="sudo"; else
    echo "install-deps: need root to install: ${missing[*]}" >&2; exit 1
  fi
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -q
$sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
