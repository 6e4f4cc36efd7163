cmake_minimum_required(VERSION 3.25)
project(pavedem VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# -ffp-contract=off: no fused multiply-add contraction, so results do not depend on how the compiler schedules a sum.
# -fno-math-errno: sqrt is an instruction, not a call that may set errno (lets contact kernels vectorise).
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG -ffp-contract=off -fno-math-errno")
add_compile_options(-Wall -Wextra -Wpedantic)

find_package(OpenMP REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)  # fusion/line_stream: the reader thread of --sensor-stream
find_package(Ceres 2.1 REQUIRED)  # calibration/: the nonlinear least squares of `pavedem calibrate`

option(PAVEDEM_TESTS "Build the test suite" ON)
option(PAVEDEM_BENCH "Build the benchmarks" OFF)

file(GLOB_RECURSE PAVEDEM_SOURCES CONFIGURE_DEPENDS src/pavedem/*.cpp)
# The git commit of the tree, rewritten at every build only when it changes (core/version.hpp reads it).
set(PAVEDEM_REVISION ${CMAKE_BINARY_DIR}/generated/revision.cpp)
set(PAVEDEM_REVISION_CMD ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${PAVEDEM_REVISION}
    -P ${PROJECT_SOURCE_DIR}/cmake/revision.cmake)
execute_process(COMMAND ${PAVEDEM_REVISION_CMD})
add_custom_target(pavedem_revision COMMAND ${PAVEDEM_REVISION_CMD} BYPRODUCTS ${PAVEDEM_REVISION} VERBATIM)
add_library(pavedem_core STATIC ${PAVEDEM_SOURCES} ${PAVEDEM_REVISION})
add_dependencies(pavedem_core pavedem_revision)
# `pavedem sweep` runs the Python package of this source tree (python/pavedem) while it is there, else the installed one.
set_source_files_properties(src/pavedem/io/sweep.cpp PROPERTIES
  COMPILE_DEFINITIONS PAVEDEM_PYTHON_DIR="${PROJECT_SOURCE_DIR}/python")
target_include_directories(pavedem_core PUBLIC src)
# The Python scripts that draw plots, embedded in the binary so that an installed pavedem needs no data files: SRC
# becomes the string NAME in namespace NS of the header build/generated/HEADER.
function(pavedem_embed_script src header ns name)
  file(READ ${PROJECT_SOURCE_DIR}/${src} PAVEDEM_EMBED_TEXT)
  set(PAVEDEM_EMBED_SOURCE ${src})
  set(PAVEDEM_EMBED_NAMESPACE ${ns})
  set(PAVEDEM_EMBED_NAME ${name})
  configure_file(${PROJECT_SOURCE_DIR}/cmake/embedded_script.hpp.in ${CMAKE_BINARY_DIR}/generated/${header} @ONLY)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${src})
endfunction()
pavedem_embed_script(src/pavedem/io/report.py pavedem/io/report_py.hpp pavedem::io kReportPy)  # pavedem analyze
pavedem_embed_script(src/pavedem/calibration/modulus_plots.py pavedem/calibration/modulus_plots_py.hpp
                     pavedem::calibration kModulusPlotsPy)  # pavedem calibrate modulus
target_include_directories(pavedem_core PUBLIC ${CMAKE_BINARY_DIR}/generated)
target_compile_definitions(pavedem_core PUBLIC PAVEDEM_VERSION="${PROJECT_VERSION}")
target_link_libraries(pavedem_core PUBLIC Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json
                      tomlplusplus::tomlplusplus OpenMP::OpenMP_CXX Threads::Threads)
target_link_libraries(pavedem_core PRIVATE Ceres::ceres)

# The built-in default scene (`pavedem run` with no scene) is examples/default.toml, compiled in.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/default.toml)
file(READ ${PROJECT_SOURCE_DIR}/examples/default.toml PAVEDEM_DEFAULT_SCENE)
configure_file(apps/default_scene.cpp.in ${PROJECT_BINARY_DIR}/generated/default_scene.cpp @ONLY)
add_executable(pavedem apps/pavedem_main.cpp ${PROJECT_BINARY_DIR}/generated/default_scene.cpp)
target_link_libraries(pavedem PRIVATE pavedem_core CLI11::CLI11)

if(PAVEDEM_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(studies)  # the closed-form sweeps of studies/impact_energy_packing.sh, built with the tests' helpers
endif()
if(PAVEDEM_BENCH)
  add_subdirectory(bench)
endif()
