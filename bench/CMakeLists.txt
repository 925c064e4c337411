# wingman_bench: Google Benchmark timings of the per-UAV step function and of whole in-process
# runs (figures and how to reproduce them: docs/performance.md). Writes no files.
find_package(benchmark REQUIRED)
add_executable(wingman_bench core_bench.cpp)
target_link_libraries(wingman_bench PRIVATE wingman::sim benchmark::benchmark)
target_compile_definitions(wingman_bench PRIVATE WINGMAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
wingman_warnings(wingman_bench)

# wingman_dds_floor: Fast DDS latency and throughput between two processes for wingman's sample
# type, on wingman's own DDS layer (the floor under `wingman run`; bench/formation.sh prints it).
add_executable(wingman_dds_floor dds_floor.cpp)
target_link_libraries(wingman_dds_floor PRIVATE wingman::transport wingman::util)
wingman_warnings(wingman_dds_floor)

# wingman_vm_costs: what this machine's kernel charges for a page fault, a populated page, a
# timer wake-up and a system call (bench/formation.sh prints it; docs/performance.md#machine).
add_executable(wingman_vm_costs vm_costs.cpp)
wingman_warnings(wingman_vm_costs)

# wingman_web_bench: the monitor's live server per snapshot at 200 and 500 UAVs (the dashboard's
# JSON, the Foxglove channels; docs/performance.md#dashboard-cost). It reaches the server's
# private state (web/src), as its tests do not need to.
add_executable(wingman_web_bench web_bench.cpp)
target_link_libraries(wingman_web_bench PRIVATE wingman::web wingman::scenario wingman::topology benchmark::benchmark)
target_include_directories(wingman_web_bench PRIVATE ${PROJECT_SOURCE_DIR}/web/src)
wingman_warnings(wingman_web_bench)
