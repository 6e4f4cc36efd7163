# libFuzzer targets for the text input readers (docs/fuzzing.md). A project of its own, built with clang by
# fuzz/build.sh into build-fuzz/; the main build (../CMakeLists.txt) does not see it.
cmake_minimum_required(VERSION 3.25)
project(pavedem_fuzz LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "libFuzzer needs clang: configure with -DCMAKE_CXX_COMPILER=clang++ (fuzz/build.sh does)")
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(OpenMP REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)

get_filename_component(PAVEDEM_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)

# Every check aborts (no recovery), so that libFuzzer sees it; the library is instrumented for coverage too.
set(SAN -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
    -fsanitize-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/ubsan_ignore.txt)
add_compile_options(-O1 -g ${SAN})
add_link_options(${SAN})

# The same sources as the main build; a static archive, so a target links only what load_scene needs.
# toml++ and fmt header-only: the parser itself is instrumented and fuzzed, not a prebuilt shared library.
file(GLOB_RECURSE PAVEDEM_SOURCES CONFIGURE_DEPENDS ${PAVEDEM_ROOT}/src/pavedem/*.cpp)
add_library(pavedem_fuzz_core STATIC ${PAVEDEM_SOURCES})
target_compile_options(pavedem_fuzz_core PRIVATE -fsanitize=fuzzer-no-link)
# toml++'s debug asserts off, as in the release library of the main build (fuzz/toml_config.hpp).
target_compile_options(pavedem_fuzz_core PUBLIC "SHELL:-include ${CMAKE_CURRENT_SOURCE_DIR}/toml_config.hpp")
target_include_directories(pavedem_fuzz_core PUBLIC ${PAVEDEM_ROOT}/src)
target_compile_definitions(pavedem_fuzz_core PUBLIC PAVEDEM_VERSION="fuzz" TOML_HEADER_ONLY=1 TOML_EXCEPTIONS=1)
target_link_libraries(pavedem_fuzz_core PUBLIC Eigen3::Eigen fmt::fmt-header-only nlohmann_json::nlohmann_json
                      OpenMP::OpenMP_CXX)

foreach(t scene spheres set)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${t} PRIVATE pavedem_fuzz_core)
endforeach()
