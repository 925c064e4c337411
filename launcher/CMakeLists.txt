# wingman_launcher: `wingman run`: starts the processes of a run (monitor, fork server, agents,
# a Discovery Server of its own), supervises and reaps them, and tears the run down.
add_library(wingman_launcher STATIC src/launcher.cpp src/discovery_server.cpp
                                    src/participant_ids.cpp src/processes.cpp)
add_library(wingman::launcher ALIAS wingman_launcher)
target_include_directories(wingman_launcher PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                            PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(wingman_launcher PUBLIC wingman::runtime
                                       PRIVATE wingman::security wingman::scenario wingman::util)
wingman_warnings(wingman_launcher)
