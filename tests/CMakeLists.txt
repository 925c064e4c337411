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

# The editable topology document behind `wingman topology edit`.
add_executable(editor_test editor_test.cpp)
target_link_libraries(editor_test PRIVATE wingman::topology GTest::gtest_main)
target_compile_definitions(editor_test PRIVATE WINGMAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
wingman_warnings(editor_test)
gtest_discover_tests(editor_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# CLI tests: the real `wingman` executable as a child process (exit codes, stderr, drawings).
add_executable(cli_test cli_test.cpp)
target_link_libraries(cli_test PRIVATE wingman::util GTest::gtest_main)
target_compile_definitions(cli_test PRIVATE
  WINGMAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  WINGMAN_BIN="$<TARGET_FILE:wingman>")
add_dependencies(cli_test wingman)
wingman_warnings(cli_test)
gtest_discover_tests(cli_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# util: "did you mean" suggestions, and CLI11 parse errors explained with them.
add_executable(util_test util_test.cpp)
target_link_libraries(util_test PRIVATE wingman::util wingman::cli_options GTest::gtest_main)
wingman_warnings(util_test)
gtest_discover_tests(util_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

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

# A test of real runs (wingman, its agents and monitor as processes): the paths it is given, the
# executables it runs built first, warnings; its tests one at a time (each run takes the machine).
function(wingman_run_test target timeout)
  target_compile_definitions(${target} PRIVATE
    WINGMAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    WINGMAN_BIN="$<TARGET_FILE:wingman>")
  add_dependencies(${target} wingman wingman-agent wingman-monitor)
  wingman_warnings(${target})
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${timeout} RUN_SERIAL TRUE)
endfunction()

# Distributed runs: real agent and monitor processes over real DDS, each test on its own domain.
add_executable(distributed_test distributed_test.cpp)
target_link_libraries(distributed_test PRIVATE wingman::util GTest::gtest_main)
wingman_run_test(distributed_test 300)

# A monitor that can come and go: --attach, the launcher replacing a realtime monitor that dies
# (domains 83 and 84).
add_executable(attach_test attach_test.cpp)
target_link_libraries(attach_test PRIVATE wingman::sim wingman::util GTest::gtest_main)
wingman_run_test(attach_test 300)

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
    WINGMAN_CONTAINER_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/container"
    WINGMAN_WEB_VENDOR_DIR="${WINGMAN_WEB_VENDOR}")
  add_dependencies(container_test wingman wingman_web)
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
target_compile_definitions(hosts_test PRIVATE WINGMAN_LINKEM="$<TARGET_FILE:wingman_linkem>")
add_dependencies(hosts_test wingman_linkem)
wingman_run_test(hosts_test 180)

# Security and the boundary: `wingman security init`, secure runs, and wingman_rogue, a hostile
# participant (tests/rogue.cpp) that forges, garbles and impersonates. Own domains 70-74; needs
# the openssl tool (scripts/install-deps.sh) and fails, never skips, without it.
add_executable(wingman_rogue rogue.cpp)
target_link_libraries(wingman_rogue PRIVATE wingman::transport wingman::security)
wingman_warnings(wingman_rogue)
add_executable(security_test security_test.cpp)
target_link_libraries(security_test PRIVATE wingman::util GTest::gtest_main)
target_compile_definitions(security_test PRIVATE WINGMAN_ROGUE="$<TARGET_FILE:wingman_rogue>")
add_dependencies(security_test wingman_rogue)
wingman_run_test(security_test 300)

# The fuzz targets (tests/fuzz/) without libFuzzer: each replays its seeds and every input a
# fuzzer once failed on (tests/fuzz/regressions/<target>/), so a crash found stays a test.
foreach(target topology scenario samples hosts security)
  add_executable(fuzz_replay_${target} fuzz/fuzz_${target}.cpp fuzz/replay.cpp)
  target_compile_definitions(fuzz_replay_${target} PRIVATE WINGMAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  wingman_warnings(fuzz_replay_${target})
endforeach()
target_link_libraries(fuzz_replay_topology PRIVATE wingman::topology)
target_link_libraries(fuzz_replay_scenario PRIVATE wingman::scenario)
target_link_libraries(fuzz_replay_samples PRIVATE wingman::protocol)
target_link_libraries(fuzz_replay_hosts PRIVATE wingman::transport)
target_link_libraries(fuzz_replay_security PRIVATE wingman::security)
set(fuzz_inputs_topology ${PROJECT_SOURCE_DIR}/topology ${PROJECT_SOURCE_DIR}/tests/topology/bad)
set(fuzz_inputs_scenario ${PROJECT_SOURCE_DIR}/scenarios ${PROJECT_SOURCE_DIR}/tests/scenario/bad)
set(fuzz_inputs_hosts ${PROJECT_SOURCE_DIR}/tests/fuzz/hosts)
# samples and security write their seeds (valid messages, a security folder's files) themselves.
set(fuzz_inputs_samples ${CMAKE_CURRENT_BINARY_DIR}/fuzz-seeds/samples)
set(fuzz_inputs_security ${CMAKE_CURRENT_BINARY_DIR}/fuzz-seeds/security)
foreach(target topology scenario samples hosts security)
  add_test(NAME Fuzz.${target}ReplaysItsSeedsAndRegressions
           COMMAND ${CMAKE_COMMAND} -E env WINGMAN_FUZZ_SEEDS=${CMAKE_CURRENT_BINARY_DIR}/fuzz-seeds/${target}
                   $<TARGET_FILE:fuzz_replay_${target}> ${fuzz_inputs_${target}}
                   ${PROJECT_SOURCE_DIR}/tests/fuzz/regressions/${target})
  set_tests_properties(Fuzz.${target}ReplaysItsSeedsAndRegressions PROPERTIES TIMEOUT 120)
endforeach()

# The monitor's web server: bad requests, floods and connection churn against the server in
# process; a real Foxglove client (Node, @foxglove/ws-protocol) against `wingman run --http`; the
# dashboard in headless Debian chromium (puppeteer-core). The Node packages come from npm at
# build time, pinned by tests/web/package-lock.json. Without node, the packages or chromium the
# tests fail, never skip. Own domains 61-62.
find_package(nlohmann_json 3 REQUIRED)
find_program(WINGMAN_NODE_EXE node)
find_program(WINGMAN_CHROMIUM_EXE chromium)
if(NOT WINGMAN_NODE_EXE)
  set(WINGMAN_NODE_EXE /usr/bin/node)  # the tests fail, naming it
endif()
if(NOT WINGMAN_CHROMIUM_EXE)
  set(WINGMAN_CHROMIUM_EXE /usr/bin/chromium)
endif()
set(test_npm ${CMAKE_CURRENT_BINARY_DIR}/web-npm)
file(MAKE_DIRECTORY ${test_npm})
add_custom_command(
  OUTPUT ${test_npm}/npm-ci.stamp
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/web/package.json
                                   ${CMAKE_CURRENT_SOURCE_DIR}/web/package-lock.json ${test_npm}
  COMMAND ${NPM_EXECUTABLE} ci --no-audit --no-fund --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${test_npm}/npm-ci.stamp
  WORKING_DIRECTORY ${test_npm}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/web/package.json ${CMAKE_CURRENT_SOURCE_DIR}/web/package-lock.json
  COMMENT "npm ci: the web tests' Node clients (tests/web/package-lock.json)"
  VERBATIM)
add_custom_target(web_test_npm ALL DEPENDS ${test_npm}/npm-ci.stamp)

# A test target of the web pages (web_support.h): the paths it defines, node, chromium, its Node
# packages and its own output folder under the build tree.
function(wingman_web_test target out)
  target_compile_definitions(${target} PRIVATE
    WINGMAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    WINGMAN_BIN="$<TARGET_FILE:wingman>"
    WINGMAN_NODE="${WINGMAN_NODE_EXE}"
    WINGMAN_CHROMIUM="${WINGMAN_CHROMIUM_EXE}"
    WINGMAN_TEST_NODE_MODULES="${test_npm}/node_modules"
    WINGMAN_TEST_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/${out}")
  add_dependencies(${target} wingman web_test_npm)
  wingman_warnings(${target})
endfunction()
add_executable(web_test web_test.cpp)
target_link_libraries(web_test PRIVATE wingman::web wingman::scenario wingman::util Boost::boost
                                       nlohmann_json::nlohmann_json GTest::gtest_main)
wingman_web_test(web_test web-out)
add_dependencies(web_test wingman-agent wingman-monitor)
gtest_discover_tests(web_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)

# README's commands run as written (readme_test.sh: the ```sh blocks after <!-- test -->, from a
# temporary folder, checking the lines README marks #>): the tour's sim, run, faults, security,
# dashboard (port 8080) and compare. DDS domain 0, as README's commands (no other test uses it).
add_test(NAME readme_commands
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_test.sh ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_BINARY_DIR})
set_tests_properties(readme_commands PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)

# The dashboard's number formatter, the very file the page loads, in Node.
add_test(NAME WebFormat.NumbersKeepIntegerZerosAndLoseTrailingDecimalZeros
         COMMAND ${WINGMAN_NODE_EXE} ${CMAKE_CURRENT_SOURCE_DIR}/web/format_test.js
                 ${PROJECT_SOURCE_DIR}/web/page/format.js)
set_tests_properties(WebFormat.NumbersKeepIntegerZerosAndLoseTrailingDecimalZeros PROPERTIES TIMEOUT 60)

# wingman topology edit: the real executable over HTTP (bad requests, stale files, saves) and
# its page in headless chromium (tests/web/editor_check.js, the Node packages of web_test). No DDS.
add_executable(editor_web_test editor_web_test.cpp)
target_link_libraries(editor_web_test PRIVATE wingman::scenario wingman::util Boost::boost
                                              nlohmann_json::nlohmann_json GTest::gtest_main)
wingman_web_test(editor_web_test editor-out)
gtest_discover_tests(editor_web_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# The layout from the outside (issue 26): guides and project files present, README short, topic
# names in one file, no long source files, security without Fast DDS, CLI11 only in cli/ and the
# mains.
add_test(NAME Layout.TheTreeKeepsItsRules
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layout_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(Layout.TheTreeKeepsItsRules PROPERTIES TIMEOUT 60)

# `wingman kube`: its manifests against Kubernetes' schemas offline (Node kubernetes-models, pinned
# by tests/kube/package-lock.json, npm ci at build time as for tests/web), what each pod may
# read, determinism, refusals. No DDS. Playing them for real is in container_test.
set(kube_npm ${CMAKE_CURRENT_BINARY_DIR}/kube-npm)
file(MAKE_DIRECTORY ${kube_npm})
add_custom_command(
  OUTPUT ${kube_npm}/npm-ci.stamp
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/kube/package.json
                                   ${CMAKE_CURRENT_SOURCE_DIR}/kube/package-lock.json ${kube_npm}
  COMMAND ${NPM_EXECUTABLE} ci --no-audit --no-fund --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${kube_npm}/npm-ci.stamp
  WORKING_DIRECTORY ${kube_npm}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kube/package.json ${CMAKE_CURRENT_SOURCE_DIR}/kube/package-lock.json
  COMMENT "npm ci: kubernetes-models for the kube test (tests/kube/package-lock.json)"
  VERBATIM)
add_custom_target(kube_test_npm ALL DEPENDS ${kube_npm}/npm-ci.stamp)
add_executable(kube_test kube_test.cpp)
target_link_libraries(kube_test PRIVATE wingman::util yaml-cpp GTest::gtest_main)
target_compile_definitions(kube_test PRIVATE
  WINGMAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  WINGMAN_BIN="$<TARGET_FILE:wingman>"
  WINGMAN_NODE="${WINGMAN_NODE_EXE}"
  WINGMAN_TEST_NODE_MODULES="${kube_npm}/node_modules"
  WINGMAN_TEST_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/kube-out")
add_dependencies(kube_test wingman kube_test_npm)
wingman_warnings(kube_test)
gtest_discover_tests(kube_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# Live re-parenting (--http-control): the monitor's check, the control port over raw HTTP, and a
# realtime run steered from the dashboard in headless chromium and replayed in `wingman sim`
# (tests/web/reparent_check.js, the Node packages of web_test). DDS domain 37.
add_executable(reparent_test reparent_test.cpp)
target_link_libraries(reparent_test PRIVATE wingman::monitor wingman::web wingman::scenario wingman::util
                                            Boost::boost nlohmann_json::nlohmann_json GTest::gtest_main)
target_include_directories(reparent_test PRIVATE ${PROJECT_SOURCE_DIR}/monitor/src)
wingman_web_test(reparent_test reparent-out)
add_dependencies(reparent_test wingman-agent wingman-monitor)
gtest_discover_tests(reparent_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 400 RUN_SERIAL TRUE)
