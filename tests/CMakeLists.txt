find_package(GTest REQUIRED)
include(GoogleTest)

# Every tests/test_*.cpp goes into one GoogleTest binary; each test becomes its own CTest case.
file(GLOB PAVEDEM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(pavedem_tests ${PAVEDEM_TEST_SOURCES})
target_link_libraries(pavedem_tests PRIVATE pavedem_core GTest::gtest_main)
target_compile_definitions(pavedem_tests PRIVATE
  PAVEDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PAVEDEM_BINARY="$<TARGET_FILE:pavedem>")
gtest_discover_tests(pavedem_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

# Python checks of the command line and its files (Debian's system Python, which sees python3-vtk9 and numpy).
find_program(SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
file(GLOB PAVEDEM_PY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/py/test_*.py)
foreach(t ${PAVEDEM_PY_TESTS})
  get_filename_component(name ${t} NAME_WE)
  add_test(NAME py.${name} COMMAND ${SYSTEM_PYTHON} ${t})
  set_tests_properties(py.${name} PROPERTIES
    ENVIRONMENT "PAVEDEM=$<TARGET_FILE:pavedem>;PAVEDEM_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONPATH=${PROJECT_SOURCE_DIR}/python"
    SKIP_RETURN_CODE 77  # a test whose Python modules are missing says which and exits 77
    TIMEOUT 600)
endforeach()

# The C++ sources follow .clang-format (scripts/check_format.sh; Debian 12's clang-format, which scripts/test.sh
# installs).
add_test(NAME format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_format.sh)
