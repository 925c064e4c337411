# wingman_runtime: what the processes of a run share: their options (no command-line library),
# the stop request, the failures that end a run, exit codes, scheduling, logging, malloc tuning.
find_package(spdlog REQUIRED)
add_library(wingman_runtime STATIC src/options.cpp src/process.cpp)
add_library(wingman::runtime ALIAS wingman_runtime)
target_include_directories(wingman_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(wingman_runtime PUBLIC wingman::transport PRIVATE wingman::util spdlog::spdlog)
wingman_warnings(wingman_runtime)
