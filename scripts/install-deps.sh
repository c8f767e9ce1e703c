#!/usr/bin/env bash
# Installs every build and test dependency of coactive from Debian 12's packages (chromium runs
# the browser interface's end-to-end test).
# Idempotent: packages already installed are left alone; nothing is done when all are present.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev nlohmann-json3-dev
  liburdfdom-dev libtinyxml2-dev liborocos-kdl-dev
  libfcl-dev libccd-dev libassimp-dev
  libompl-dev libdlib-dev libtbb-dev libsqlite3-dev libpqxx-dev postgresql
  libcli11-dev libcpp-httplib-dev libssl-dev zlib1g-dev libyaml-cpp-dev libkissfft-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  doxygen
  python3-dev python3-pybind11 python3-numpy python3-pytest
  chromium
)
# node and npm build the browser interface; any installation of them will do (Debian's
# packages are installed only when the commands are missing).
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi

missing=()
for package in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$package")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages are installed"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
