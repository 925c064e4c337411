# wingman_reference: the reference rule: which sample each follower flies on, from which leader,
# after which events (delays, losses, cuts, switches, failover), in `wingman sim`, every agent and
# the monitor alike. No DDS, logging or files.
add_library(wingman_reference STATIC src/event.cpp src/links.cpp src/reference.cpp)
add_library(wingman::reference ALIAS wingman_reference)
target_include_directories(wingman_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(wingman_reference PUBLIC wingman::scenario)
wingman_warnings(wingman_reference)
