# libFuzzer targets. Configure a separate build with clang and the sanitizer flags on everything:
#   CXX=clang++ cmake -S . -B build-fuzz -DWINGMAN_FUZZ=ON -DWINGMAN_TESTS=OFF \
#     -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined,fuzzer-no-link"
# (./build.sh fuzz does exactly this and runs it).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "WINGMAN_FUZZ needs clang (CXX=clang++)")
endif()
add_executable(fuzz_topology fuzz_topology.cpp)
target_link_libraries(fuzz_topology PRIVATE wingman::topology)
target_link_options(fuzz_topology PRIVATE -fsanitize=fuzzer)
wingman_warnings(fuzz_topology)
