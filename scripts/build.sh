#!/usr/bin/env bash
# Installs what is missing, then configures and builds coactive into build/ (the CLI ends up
# at build/coactive) and the browser interface into web/dist. Extra arguments are passed to
# CMake's configure step.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build-web.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build build --parallel "$(nproc)"
