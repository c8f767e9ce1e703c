#!/usr/bin/env bash
# Builds the browser interface into web/dist (npm ci, then the bundle), served by
# `coactive serve`. Without node or npm, or when the registry cannot be reached, it says so
# and exits 0: the C++ build and its tests do not need the interface (the browser test then
# skips).
set -uo pipefail
cd "$(dirname "$0")/../web"
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  echo "build-web: node or npm not found; the browser interface is not built"
  exit 0
fi
if ! npm ci --no-audit --no-fund; then
  echo "build-web: npm ci failed (no registry?); the browser interface is not built"
  exit 0
fi
if ! npm run build; then
  echo "build-web: the web build failed" >&2
  exit 1
fi
