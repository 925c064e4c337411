# wingman_dds: DDS participant, topics and QoS (one place), IDL <-> core conversion.
# wingman-agent (one UAV per process) and wingman-monitor, both on top of it.
find_package(spdlog REQUIRED)
add_library(wingman_dds STATIC src/dds.cpp src/options.cpp)
add_library(wingman::dds ALIAS wingman_dds)
target_include_directories(wingman_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(wingman_dds PUBLIC wingman::idl wingman::scenario CLI11::CLI11 spdlog::spdlog)
wingman_warnings(wingman_dds)

add_executable(wingman-agent src/agent_main.cpp)
target_link_libraries(wingman-agent PRIVATE wingman::dds wingman::sim)
wingman_warnings(wingman-agent)

add_executable(wingman-monitor src/monitor_main.cpp)
target_link_libraries(wingman-monitor PRIVATE wingman::dds wingman::sim wingman::util)
wingman_warnings(wingman-monitor)
