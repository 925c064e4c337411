# wingman_bench: Google Benchmark timings of the per-UAV step function and of whole in-process
# runs (figures and how to reproduce them: BENCHMARKS.md). Writes no files.
find_package(benchmark REQUIRED)
add_executable(wingman_bench core_bench.cpp)
target_link_libraries(wingman_bench PRIVATE wingman::sim benchmark::benchmark)
target_compile_definitions(wingman_bench PRIVATE WINGMAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
wingman_warnings(wingman_bench)
