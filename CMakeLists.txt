cmake_minimum_required(VERSION 3.25)
project(wingman VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(WINGMAN_WERROR "Treat warnings in wingman's own code as errors" OFF)
option(WINGMAN_TESTS "Build the tests" ON)
option(WINGMAN_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(WINGMAN_BENCH "Build the benchmarks" ON)

# Every executable lands in <build>/bin.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Warnings for our own targets only (third-party headers come from /usr/include: system headers).
function(wingman_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wsign-conversion -Wnon-virtual-dtor)
  if(WINGMAN_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

find_package(Boost 1.74 REQUIRED COMPONENTS graph)
find_package(CLI11 REQUIRED)

add_subdirectory(util)
add_subdirectory(core)
add_subdirectory(topology)
add_subdirectory(scenario)
add_subdirectory(sim)
add_subdirectory(idl)
add_subdirectory(web)
add_subdirectory(agents)
add_subdirectory(cli)

if(WINGMAN_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(WINGMAN_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(WINGMAN_BENCH)
  add_subdirectory(bench)
endif()
