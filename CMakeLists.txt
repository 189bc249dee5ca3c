cmake_minimum_required(VERSION 3.22)
project(hocc VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(HOCC_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(HOCC_BUILD_TESTS "Build the GoogleTest suites" ON)
option(HOCC_BUILD_BENCH "Build the Google Benchmark suites" ON)
option(HOCC_WITH_TORCH "Build the libtorch networks (models/, baselines/)" ON)
set(HOCC_TESTS "" CACHE STRING "Test executables to build, e.g. \"test_core;test_data\" (empty: all)")

add_compile_options(-Wall -Wextra)
if(HOCC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer (clang only): every source instrumented for coverage; the targets (tests/fuzz/) link
# the fuzzer's main.
option(HOCC_FUZZ "Build the libFuzzer targets of tests/fuzz/ (clang)" OFF)
if(HOCC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HOCC_FUZZ needs clang (cmake --preset fuzz)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 REQUIRED NO_MODULE)
# OpenCV: only the core, imgproc, imgcodecs and calib3d -dev packages are installed (the full
# libopencv-dev, which carries OpenCVConfig.cmake, would add ~0.35 GB), so find them directly.
find_path(OpenCV_INCLUDE_DIRS opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
set(OpenCV_LIBS)
foreach(m core imgproc imgcodecs calib3d)
  find_library(OpenCV_${m}_LIB opencv_${m} REQUIRED)
  list(APPEND OpenCV_LIBS ${OpenCV_${m}_LIB})
endforeach()
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
find_package(Threads REQUIRED)

set(HOCC_REFERENCE_DIR "${CMAKE_SOURCE_DIR}/tests/data/reference")
set(HOCC_SOURCE_DIR "${CMAKE_SOURCE_DIR}")

include(cmake/hocc_module.cmake)

add_subdirectory(core)
# Modules to build (all by default). A developer working on one module can configure with, e.g.,
# -DHOCC_MODULES="data;eval" to leave the others out of the build.
set(HOCC_MODULES "data;metrics;render;models;baselines;eval" CACHE STRING "Modules to build after core")
foreach(dir ${HOCC_MODULES})
  if(EXISTS ${CMAKE_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# The absolute paths that tests and benchmarks look things up by, compiled into one source of their
# own (tests/common/paths.h) so that every other test source compiles the same in any checkout.
if(HOCC_BUILD_TESTS OR HOCC_BUILD_BENCH)
  add_library(hocc_test_paths STATIC tests/common/paths.cpp)
  target_include_directories(hocc_test_paths PUBLIC ${CMAKE_SOURCE_DIR}/tests)
  target_compile_definitions(hocc_test_paths PRIVATE HOCC_SOURCE_DIR="${HOCC_SOURCE_DIR}"
    HOCC_REFERENCE_DIR="${HOCC_REFERENCE_DIR}" HOCC_BINARY_DIR="${CMAKE_BINARY_DIR}"
    HOCC_EXE="$<$<TARGET_EXISTS:hocc>:$<TARGET_FILE:hocc>>")
endif()
if(HOCC_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(HOCC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(HOCC_BUILD_BENCH AND EXISTS ${CMAKE_SOURCE_DIR}/bench/CMakeLists.txt)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
