# wingman: the user-facing command-line tool.
find_package(nlohmann_json 3 REQUIRED)
add_executable(wingman main.cpp topology_cmd.cpp sim_cmd.cpp run_cmd.cpp plot_cmd.cpp compose_cmd.cpp
                       kube_cmd.cpp
                       security_cmd.cpp)
target_link_libraries(wingman PRIVATE wingman::dds wingman::sim wingman::scenario wingman::topology
                                      wingman::util wingman::web CLI11::CLI11
                                      nlohmann_json::nlohmann_json wingman_tid_cache)
wingman_warnings(wingman)
# `wingman run` starts these from its own folder.
add_dependencies(wingman wingman-agent wingman-monitor)
