add_executable(coactive_cli cli/main.cpp cli/command_line.cpp cli/commands.cpp cli/command_support.cpp cli/bench_sample.cpp cli/features_commands.cpp cli/experiment_commands.cpp cli/model_commands.cpp cli/errors.cpp cli/progress.cpp cli/joint_trajectories.cpp cli/serve.cpp cli/bench_restart.cpp cli/bench_load.cpp)
set_target_properties(coactive_cli PROPERTIES OUTPUT_NAME coactive RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(coactive_cli PRIVATE coactive::coactive CLI11::CLI11 PkgConfig::HTTPLIB Threads::Threads coactive_warnings)
target_compile_definitions(coactive_cli PRIVATE COACTIVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
