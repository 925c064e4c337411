# wingman_transport: the DDS plumbing: one participant per process, every QoS (participant.cpp),
# discovery (host map, static discovery, the port formula), the notifier, the lockstep credits.
find_package(spdlog REQUIRED)
add_library(wingman_transport STATIC src/participant.cpp src/discovery.cpp src/notifier.cpp
                                     src/credits.cpp src/datagram.cpp)
add_library(wingman::transport ALIAS wingman_transport)
target_include_directories(wingman_transport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(wingman_transport PUBLIC wingman::protocol wingman::topology
                                        PRIVATE wingman::security spdlog::spdlog)
wingman_warnings(wingman_transport)

# The programs that run a participant get a cached gettid for Fast DDS (src/tid_cache.cpp): an
# object library, so that its syscall() is always linked in and takes precedence over libc's.
add_library(wingman_tid_cache OBJECT src/tid_cache.cpp)
target_link_libraries(wingman_tid_cache PUBLIC ${CMAKE_DL_LIBS})
wingman_warnings(wingman_tid_cache)
