find_package(GTest REQUIRED)
include(GoogleTest)

# Library tests: rules with their exact messages, derived data, generators, hostile inputs,
# the bad-file corpus.
add_executable(topology_test topology_test.cpp)
target_link_libraries(topology_test PRIVATE wingman::topology GTest::gtest_main)
target_compile_definitions(topology_test PRIVATE
  WINGMAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
wingman_warnings(topology_test)
gtest_discover_tests(topology_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# CLI tests: the real `wingman` executable as a child process (exit codes, stderr, drawings).
add_executable(cli_test cli_test.cpp)
target_link_libraries(cli_test PRIVATE wingman::util GTest::gtest_main)
target_compile_definitions(cli_test PRIVATE
  WINGMAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  WINGMAN_BIN="$<TARGET_FILE:wingman>")
add_dependencies(cli_test wingman)
wingman_warnings(cli_test)
gtest_discover_tests(cli_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
