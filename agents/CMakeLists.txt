# wingman_dds: DDS participant, topics and QoS (one place), IDL <-> core conversion, options.
# wingman_runtime: the agent, the monitor, the live view and the leader's samples (LeaderInput),
# as a library; wingman-agent and wingman-monitor are mains that parse options and run it.
find_package(spdlog REQUIRED)
find_package(OpenSSL 3 REQUIRED)
add_library(wingman_dds STATIC src/dds.cpp src/boundary.cpp src/security.cpp src/options.cpp)
add_library(wingman::dds ALIAS wingman_dds)
target_include_directories(wingman_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(wingman_dds PUBLIC wingman::idl wingman::scenario CLI11::CLI11 spdlog::spdlog
                                  PRIVATE OpenSSL::Crypto wingman::util wingman::web)
wingman_warnings(wingman_dds)

add_library(wingman_runtime STATIC src/runtime.cpp src/leader_input.cpp src/agent.cpp
                                   src/monitor.cpp src/live_view.cpp src/web_feed.cpp)
add_library(wingman::runtime ALIAS wingman_runtime)
target_link_libraries(wingman_runtime PUBLIC wingman::dds wingman::sim PRIVATE wingman::util wingman::web)
wingman_warnings(wingman_runtime)

# The programs that run a participant get a cached gettid for Fast DDS (src/tid_cache.cpp): an
# object library, so that its syscall() is always linked in and takes precedence over libc's.
add_library(wingman_tid_cache OBJECT src/tid_cache.cpp)
target_link_libraries(wingman_tid_cache PUBLIC ${CMAKE_DL_LIBS})
wingman_warnings(wingman_tid_cache)

add_executable(wingman-agent src/agent_main.cpp)
target_link_libraries(wingman-agent PRIVATE wingman::runtime wingman::util wingman_tid_cache)
wingman_warnings(wingman-agent)

add_executable(wingman-monitor src/monitor_main.cpp)
target_link_libraries(wingman-monitor PRIVATE wingman::runtime wingman_tid_cache)
wingman_warnings(wingman-monitor)
