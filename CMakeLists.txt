cmake_minimum_required(VERSION 3.20)
project(usbl VERSION 0.1.0 DESCRIPTION "Open USBL acoustic positioning toolkit" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(USBL_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(USBL_BUILD_TESTS "Build the GoogleTest suites" ON)
option(USBL_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(USBL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

# Every dependency comes from a Debian 12 package; nothing is downloaded.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
# Debian ships no CMake config for FFTW3 or libsndfile: use their pkg-config files.
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3 fftw3f)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(UsblLibrary)

add_library(usbl_warnings INTERFACE)
target_compile_options(usbl_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(USBL_WERROR)
  target_compile_options(usbl_warnings INTERFACE -Werror)
endif()
if(USBL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Library dependencies run one way: dsp and array are leaves, positioning
# builds on both, calibration on positioning; the program links all.
add_subdirectory(dsp)
add_subdirectory(array)
add_subdirectory(positioning)
add_subdirectory(calibration)
add_subdirectory(simulation)
add_subdirectory(apps)
add_subdirectory(tools)  # validation programs (built, not run by ctest)

if(USBL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(USBL_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(benchmarks)
  else()
    message(STATUS "Google Benchmark not found: benchmarks are not built")
  endif()
endif()
