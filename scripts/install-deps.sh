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
  # DDS-Security: OpenSSL 3 (the library Fast DDS links; the tool checks our files in the tests)
  libssl-dev openssl
  # tests, benchmarks, fuzzing (clang's libFuzzer runtime)
  libgtest-dev libgmock-dev libbenchmark-dev clang libclang-rt-14-dev
  # drawing topologies, figures; bc for bench/formation.sh
  graphviz gnuplot-nox bc
  # a lossy loopback in a network namespace (tests/hosts_test.cpp: iptables' statistic match)
  iptables
  # containers (tests/container_test.cpp): podman with runc, podman-compose, and debootstrap for
  # the base image (no registry is reachable from CI); for `podman kube play`, catatonit (its
  # pods' infra containers; only a Recommends of podman) and the dnsname plugin with dnsmasq
  # (pods find each other by name on a user network)
  podman runc podman-compose debootstrap
  catatonit golang-github-containernetworking-plugin-dnsname dnsmasq-base
  # the dashboard's tests (tests/web_test.cpp drive Debian's chromium with puppeteer-core)
  chromium
)
# Node.js >= 18 and npm: npm ci fetches the dashboard's front-end libraries and the web tests'
# Node clients at build time. A node and npm already on PATH are used as they are (a CI image's
# NodeSource node carries its own npm, which conflicts with Debian's npm package, and Debian's
# nodejs + npm are some 450 packages); without node, Debian's nodejs and npm are installed.
node_min=18
if ! command -v node >/dev/null 2>&1; then
  packages+=(nodejs)
  if ! command -v npm >/dev/null 2>&1; then packages+=(npm); fi
elif ! command -v npm >/dev/null 2>&1; then
  if dpkg-query -W -f='${Status} ${Version}' nodejs 2>/dev/null | grep -q '^install ok installed ' &&
     ! dpkg-query -W -f='${Version}' nodejs | grep -q nodesource; then
    packages+=(npm)  # Debian's nodejs: its npm goes with it
  else
    echo "install-deps: $(command -v node) ($(node --version 2>&1)) has no npm beside it: install" \
         "the npm that comes with this node (or remove it to get Debian's nodejs and npm)" >&2
    exit 1
  fi
fi
# After installing, or when everything was there: node and npm must run, node >= $node_min.
check_node() {
  local v major
  if ! v=$(node --version 2>/dev/null); then
    echo "install-deps: node is missing or does not run: the dashboard's build (npm ci) and the" \
         "web tests need Node.js >= $node_min and npm" >&2
    return 1
  fi
  major=${v#v}; major=${major%%.*}
  if ! [ "$major" -ge "$node_min" ] 2>/dev/null; then
    echo "install-deps: $(command -v node) is $v; the web tests (puppeteer-core 24) need Node.js" \
         ">= $node_min" >&2
    return 1
  fi
  if ! npm --version >/dev/null 2>&1; then
    echo "install-deps: npm is missing or does not run (node $v at $(command -v node))" >&2
    return 1
  fi
}

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q '^install ok installed$'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  check_node
  echo "install-deps: all ${#packages[@]} packages present (node $(node --version), npm $(npm --version))"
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
check_node
