# wingman_monitor: the formation's observer: checks who takes part, starts the run, tracks every
# follower, writes the records, shows the live view and feeds the dashboard (web/).
# wingman-monitor is its main.
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_library(wingman_monitor STATIC src/monitor.cpp src/live_view.cpp src/web_feed.cpp src/live_control.cpp
                                   src/attach.cpp src/readiness.cpp)
add_library(wingman::monitor ALIAS wingman_monitor)
target_include_directories(wingman_monitor PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(wingman_monitor PUBLIC wingman::runtime wingman::reference wingman::sim
                                      PRIVATE wingman::util wingman::web spdlog::spdlog nlohmann_json::nlohmann_json)
wingman_warnings(wingman_monitor)

add_executable(wingman-monitor src/monitor_main.cpp)
target_link_libraries(wingman-monitor PRIVATE wingman::monitor wingman::cli_options
                                              wingman_tid_cache spdlog::spdlog)
wingman_warnings(wingman-monitor)
