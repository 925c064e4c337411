# wingman: the user-facing command-line tool.
add_executable(wingman main.cpp topology_cmd.cpp)
target_link_libraries(wingman PRIVATE wingman::topology wingman::util CLI11::CLI11)
wingman_warnings(wingman)
