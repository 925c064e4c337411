# wingman_topics: the one table of topic names and partitions (no DDS: DDS-Security's
# permissions are written from it without linking Fast DDS).
add_library(wingman_topics STATIC src/topics.cpp)
add_library(wingman::topics ALIAS wingman_topics)
target_include_directories(wingman_topics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
wingman_warnings(wingman_topics)

# wingman_protocol: what goes on the wire: the topics, the IDL's bounds, the codec between core
# samples and IDL messages, and the input boundary every received message passes.
find_package(spdlog REQUIRED)
add_library(wingman_protocol STATIC src/codec.cpp src/boundary.cpp)
add_library(wingman::protocol ALIAS wingman_protocol)
target_include_directories(wingman_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(wingman_protocol PUBLIC wingman::topics wingman::idl wingman::scenario
                                       PRIVATE spdlog::spdlog)
wingman_warnings(wingman_protocol)
