#!/usr/bin/env bash
# Set-up on a fresh Debian 12 machine, as root: installs the Debian packages that are missing,
# then configures and builds cfw (Release) in ./build. Safe to run again: it only installs and
# rebuilds what changed.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(cmake make g++ pkg-config
          libeigen3-dev libnlopt-cxx-dev coinor-libipopt-dev libboost-dev
          libfmt-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev doctest-dev
          liburdfdom-dev libtinyxml-dev liborocos-kdl-dev gnuplot-nox libsuitesparse-dev
          libopenmpi-dev openmpi-bin clang-14 libclang-rt-14-dev libssl-dev libmujoco-dev libassimp-dev ccache)
missing=()
for package in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > build.log 2>&1 || { cat build.log; exit 1; }
cmake --build build -j"$(nproc)" >> build.log 2>&1 || { tail -50 build.log; exit 1; }
echo "setup: built build/bin/cfw"
