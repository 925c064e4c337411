# wingman_sim: the in-process formation simulator (on the reference rule), convergence tracking,
# and the records (trajectory.csv, summary.json) shared with the distributed monitor.
find_package(nlohmann_json 3 REQUIRED)
add_library(wingman_sim STATIC src/sim.cpp src/records_continue.cpp)
add_library(wingman::sim ALIAS wingman_sim)
target_include_directories(wingman_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(wingman_sim PUBLIC wingman::scenario wingman::reference PRIVATE wingman::util nlohmann_json::nlohmann_json)
wingman_warnings(wingman_sim)
