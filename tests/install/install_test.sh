#!/bin/sh
# Installs the build into a temporary prefix and builds the examples against it as an outside
# project would (docs/install.md). The learning-only example must configure with the heavy
# dependencies made unfindable and must not link any of them.
# Usage: install_test.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -eu
build=$1
source=$2
work=$3
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
test -f "$work/prefix/lib/cmake/coactive/coactiveConfig.cmake"
test -f "$work/prefix/include/coactive/learning/learner.h"
test -x "$work/prefix/bin/coactive"

cmake -S "$source/examples/learning-only" -B "$work/learning-only" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_DISABLE_FIND_PACKAGE_ompl=ON -DCMAKE_DISABLE_FIND_PACKAGE_fcl=ON \
  -DCMAKE_DISABLE_FIND_PACKAGE_assimp=ON -DCMAKE_DISABLE_FIND_PACKAGE_dlib=ON \
  -DCMAKE_DISABLE_FIND_PACKAGE_urdfdom=ON -DCMAKE_DISABLE_FIND_PACKAGE_orocos_kdl=ON \
  -DCMAKE_DISABLE_FIND_PACKAGE_TBB=ON > "$work/learning-only.log"
cmake --build "$work/learning-only" >> "$work/learning-only.log"
"$work/learning-only/rank_from_features" > "$work/learning-only.out"
cat "$work/learning-only.out"
grep -q "^bayes: nDCG@1 on a fresh set" "$work/learning-only.out"
grep -q '^model: {"format":"coactive-model"' "$work/learning-only.out"
if ldd "$work/learning-only/rank_from_features" | grep -E "ompl|fcl|assimp|dlib|urdf|kdl|tbb|sqlite"; then
  echo "the learning-only example links a library it should not need" >&2
  exit 1
fi

cmake -S "$source/examples" -B "$work/examples" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$work/prefix" \
  > "$work/examples.log"
cmake --build "$work/examples" >> "$work/examples.log"
"$work/examples/plan_and_rank" > "$work/examples.out"
cat "$work/examples.out"
grep -q "^Manual ranks first " "$work/examples.out"
grep -q "^TPP ranks first " "$work/examples.out"

# A component that does not exist is refused by find_package.
mkdir -p "$work/unknown"
cat > "$work/unknown/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.25)
project(unknown LANGUAGES CXX)
find_package(coactive REQUIRED COMPONENTS teleportation)
CMAKE
if cmake -S "$work/unknown" -B "$work/unknown/build" -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/unknown.log" 2>&1; then
  echo "an unknown component was accepted" >&2
  exit 1
fi
grep -q "unknown coactive component 'teleportation'" "$work/unknown.log"
echo "install test: passed"
