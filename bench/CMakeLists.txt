# Benchmarks (option PAVEDEM_BENCH in the top-level CMakeLists.txt). bench/run_peers.sh and bench/run_cases.sh
# configure their own build folders (build-bench*/) with -DPAVEDEM_BENCH=ON -DPAVEDEM_TESTS=OFF, so the everyday
# build/ is left alone.
add_executable(pavedem_bench pavedem_bench.cpp)
target_link_libraries(pavedem_bench PRIVATE pavedem_core)

# Google Benchmark micro-benchmarks of the kernels (Debian: libbenchmark-dev). Optional, so that the timing driver
# above still builds where the library is missing.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(pavedem_micro micro.cpp)
  target_link_libraries(pavedem_micro PRIVATE pavedem_core benchmark::benchmark)
else()
  message(STATUS "Google Benchmark not found (apt-get install libbenchmark-dev): pavedem_micro is not built")
endif()
