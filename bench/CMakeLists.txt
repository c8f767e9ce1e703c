find_package(benchmark REQUIRED)
add_executable(bench_foundation bench_foundation.cpp)
target_link_libraries(bench_foundation PRIVATE coactive::coactive benchmark::benchmark coactive_warnings)
