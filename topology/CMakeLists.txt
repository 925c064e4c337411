# wingman_topology: formation graphs from Graphviz DOT files (Boost.Graph), their rules and
# derived data, generators and drawings. No dependency on core/ or DDS.
add_library(wingman_topology STATIC
  src/formation.cpp
  src/ids.cpp
  src/dot_scan.cpp
  src/load.cpp
  src/dot_document.cpp
  src/dot_edit.cpp
  src/generate.cpp)
add_library(wingman::topology ALIAS wingman_topology)
target_include_directories(wingman_topology PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                            PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(wingman_topology PRIVATE Boost::graph)
wingman_warnings(wingman_topology)
