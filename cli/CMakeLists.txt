# wingman_cli_options: the run options bound to CLI11, and CLI11 parse errors that suggest the
# closest names, for the three mains (wingman-agent, wingman-monitor, wingman): the only library
# that knows CLI11.
add_library(wingman_cli_options STATIC options.cpp cli_suggest.cpp)
add_library(wingman::cli_options ALIAS wingman_cli_options)
target_include_directories(wingman_cli_options PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(wingman_cli_options PUBLIC wingman::runtime CLI11::CLI11 PRIVATE wingman::web wingman::util)
wingman_warnings(wingman_cli_options)

# wingman: the user-facing command-line tool.
find_package(nlohmann_json 3 REQUIRED)
add_executable(wingman main.cpp topology_cmd.cpp sim_cmd.cpp run_cmd.cpp plot_cmd.cpp compose_cmd.cpp
                       yaml.cpp kube_names.cpp
                       kube_cmd.cpp
                       security_cmd.cpp)
target_link_libraries(wingman PRIVATE wingman::cli_options wingman::launcher wingman::runtime wingman::transport
                                      wingman::security wingman::sim wingman::scenario
                                      wingman::topology wingman::util wingman::web CLI11::CLI11
                                      nlohmann_json::nlohmann_json wingman_tid_cache)
wingman_warnings(wingman)
# `wingman run` starts these from its own folder.
add_dependencies(wingman wingman-agent wingman-monitor)
