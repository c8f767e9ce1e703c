# Built against an installed coactive, as an outside project: only the learning_core component,
# so neither the robot, collision and planning libraries nor dlib are needed.
cmake_minimum_required(VERSION 3.25)
project(coactive_example_learning_only LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(coactive 0.1 REQUIRED COMPONENTS learning_core)
add_executable(rank_from_features rank_from_features.cpp)
target_link_libraries(rank_from_features PRIVATE coactive::learning_core)
