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
gtest_discover_tests(cli_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# Core numerics: solvers, design, the step function against exact solutions.
add_executable(core_test core_test.cpp)
target_link_libraries(core_test PRIVATE wingman::core GTest::gtest_main)
wingman_warnings(core_test)
gtest_discover_tests(core_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# Closed loops on the scenarios, records, and the bad-scenario corpus.
add_executable(sim_test sim_test.cpp)
target_link_libraries(sim_test PRIVATE wingman::sim GTest::gtest_main)
target_compile_definitions(sim_test PRIVATE WINGMAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
wingman_warnings(sim_test)
gtest_discover_tests(sim_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# Distributed runs: real agent and monitor processes over real DDS, each test on its own domain.
add_executable(distributed_test distributed_test.cpp)
target_link_libraries(distributed_test PRIVATE wingman::util GTest::gtest_main)
target_compile_definitions(distributed_test PRIVATE
  WINGMAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  WINGMAN_BIN="$<TARGET_FILE:wingman>")
add_dependencies(distributed_test wingman wingman-agent wingman-monitor)
wingman_warnings(distributed_test)
gtest_discover_tests(distributed_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)

# Containers: builds the image with podman (docker/Dockerfile) and runs the paper pair and the
# 7-UAV V one container per UAV; trajectories byte-identical to `wingman sim`. Needs root, podman,
# runc, podman-compose, debootstrap (scripts/install-deps.sh) and the Debian mirror; without them
# it fails, never skips. One CTest test (one process: the image is prepared once); cold (no base
# image, no cached layers) it takes several minutes.
option(WINGMAN_CONTAINER_TESTS "Build and run the container test (podman, as root)" ON)
if(WINGMAN_CONTAINER_TESTS)
  find_package(yaml-cpp REQUIRED)
  add_executable(container_test container_test.cpp)
  target_link_libraries(container_test PRIVATE wingman::util yaml-cpp GTest::gtest_main)
  target_compile_definitions(container_test PRIVATE
    WINGMAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    WINGMAN_BIN="$<TARGET_FILE:wingman>"
    WINGMAN_CONTAINER_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/container")
  add_dependencies(container_test wingman)
  wingman_warnings(container_test)
  add_test(NAME container_test COMMAND container_test)
  set_tests_properties(container_test PROPERTIES RUN_SERIAL TRUE TIMEOUT 2400)
endif()

# Across hosts, simulated: network namespaces joined by a bridge, UDP only, simple discovery and
# a Discovery Server; needs root (fails, never skips, without it). Own domains 55-58.
# wingman_linkem: delay and loss between network namespaces over TUN devices (tests/linkem.cpp),
# in place of tc netem, which CI's kernel lacks.
add_executable(wingman_linkem linkem.cpp)
target_link_libraries(wingman_linkem PRIVATE CLI11::CLI11)
wingman_warnings(wingman_linkem)
add_executable(hosts_test hosts_test.cpp)
target_link_libraries(hosts_test PRIVATE wingman::util GTest::gtest_main)
target_compile_definitions(hosts_test PRIVATE
  WINGMAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  WINGMAN_BIN="$<TARGET_FILE:wingman>"
  WINGMAN_LINKEM="$<TARGET_FILE:wingman_linkem>")
add_dependencies(hosts_test wingman wingman-agent wingman-monitor wingman_linkem)
wingman_warnings(hosts_test)
gtest_discover_tests(hosts_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)

# Security and the boundary: `wingman security init`, secure runs, and wingman_rogue, a hostile
# participant (tests/rogue.cpp) that forges, garbles and impersonates. Own domains 70-74; needs
# the openssl tool (scripts/install-deps.sh) and fails, never skips, without it.
add_executable(wingman_rogue rogue.cpp)
target_link_libraries(wingman_rogue PRIVATE wingman::dds)
wingman_warnings(wingman_rogue)
add_executable(security_test security_test.cpp)
target_link_libraries(security_test PRIVATE wingman::util GTest::gtest_main)
target_compile_definitions(security_test PRIVATE
  WINGMAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  WINGMAN_BIN="$<TARGET_FILE:wingman>"
  WINGMAN_ROGUE="$<TARGET_FILE:wingman_rogue>")
add_dependencies(security_test wingman wingman-agent wingman-monitor wingman_rogue)
wingman_warnings(security_test)
gtest_discover_tests(security_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
