# wingman_util: child processes with deadlines, a fork server, atomic file writes (POSIX/Linux);
# "did you mean" suggestions for mistyped names; lists of names in messages.
add_library(wingman_util STATIC src/process.cpp src/fork_server.cpp src/suggest.cpp src/text.cpp)
add_library(wingman::util ALIAS wingman_util)
target_include_directories(wingman_util PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
wingman_warnings(wingman_util)
