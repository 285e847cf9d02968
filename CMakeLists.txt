cmake_minimum_required(VERSION 3.22)
project(jumptrack VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(JumptrackOptions)   # warnings, sanitizers
include(JumptrackTesting)   # jt_add_cpputest()
include(GNUInstallDirs)     # CMAKE_INSTALL_{BIN,LIB,INCLUDE,DATA}DIR (cmake/JumptrackInstall.cmake)

option(JT_BUILD_TESTS "Build the CppUTest test binaries" ON)
option(JT_BUILD_BENCH "Build the Google Benchmark binaries" ON)
option(JT_BUILD_TOOLS "Build the jumptrack program (needs SQLite, CLI11, toml++)" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Dependencies point one way (docs/architecture.md):
#   core <- hal <- host_sim;  core <- recording <- analysis <- datasets;  all of them <- firmware <- firmware/cli
add_subdirectory(core)
add_subdirectory(hal)
add_subdirectory(host_sim)
if(JT_BUILD_TOOLS)
  add_subdirectory(recording)
endif()
add_subdirectory(analysis)
if(JT_BUILD_TOOLS)
  add_subdirectory(datasets)
  add_subdirectory(firmware)
  add_subdirectory(tools/reference)
endif()
include(JumptrackInstall)   # cmake --install, find_package(jumptrack), cpack (.deb)

if(JT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(JT_BUILD_TOOLS)
  add_subdirectory(fuzz)  # <target>_replay (ctest) in every build; libFuzzer ones: JT_BUILD_FUZZ
endif()
if(JT_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: bench/ is skipped")
  endif()
endif()
