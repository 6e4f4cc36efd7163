# Benchmarks (option PAVEDEM_BENCH in the top-level CMakeLists.txt). bench/run_peers.sh configures its own build
# folder (build-bench/) with -DPAVEDEM_BENCH=ON -DPAVEDEM_TESTS=OFF, so the everyday build/ is left alone.
add_executable(pavedem_bench pavedem_bench.cpp)
target_link_libraries(pavedem_bench PRIVATE pavedem_core)
