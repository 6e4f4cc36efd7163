# The closed-form sweeps behind docs/validation.md (studies/impact_energy_packing.sh runs them; not part of CTest).
# They use the test suite's scene helpers (tests/util.hpp, tests/impact_util.hpp, tests/packing_util.hpp), so a sweep
# and its test build their systems alike.
add_executable(impact_energy_packing impact_energy_packing.cpp)
target_include_directories(impact_energy_packing PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(impact_energy_packing PRIVATE pavedem_core)
target_compile_definitions(impact_energy_packing PRIVATE PAVEDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")  # tests/util.hpp
