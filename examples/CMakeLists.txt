# Small programs built against an installed coactive, as an outside project would
# (docs/install.md): cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<prefix>.
# learning-only/ is a project of its own that needs the learning_core component alone.
cmake_minimum_required(VERSION 3.25)
project(coactive_examples LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(coactive 0.1 REQUIRED)
add_executable(plan_and_rank plan_and_rank.cpp)
target_link_libraries(plan_and_rank PRIVATE coactive::coactive)
