cmake_minimum_required(VERSION 3.20)
project(omnilivo VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: the estimator's timing figures only mean something optimised.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(OMNILIVO_BUILD_TESTS "Build GoogleTest/RapidCheck tests" ON)
option(OMNILIVO_BUILD_SIM "Build the MuJoCo/Embree/OSMesa simulator" ON)
option(OMNILIVO_BUILD_BENCHMARKS "Build Google Benchmark programs" ON)
option(OMNILIVO_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(OMNILIVO_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(OMNILIVO_TEST_PCH "Precompile the GoogleTest/RapidCheck/Eigen headers of each test" OFF)
option(OMNILIVO_UNITY_BUILD "Compile each target's sources in batches of 8 (unity build)" ON)
set(OMNILIVO_TEST_OPT "-O1" CACHE STRING
    "Optimisation flag for the test executables in Release builds (empty: the release flags)")

if(OMNILIVO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# Unity build: most of a file's compile time here is parsing and instantiating the same Eigen,
# RapidCheck and GoogleTest templates, which a batch does once. Every file must therefore also
# compile next to the others of its target: no two files of a target may define the same name in
# an anonymous namespace, and a file that sets a macro before its includes (map_io.cpp) is left
# out with SKIP_UNITY_BUILD_INCLUSION. Turn it off for quick incremental work on one file:
# -DOMNILIVO_UNITY_BUILD=OFF.
set(CMAKE_UNITY_BUILD ${OMNILIVO_UNITY_BUILD})
set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(OmnilivoDeps)

add_subdirectory(estimator)
if(OMNILIVO_BUILD_SIM)
  add_subdirectory(sim)
endif()
add_subdirectory(validation)

if(OMNILIVO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(OMNILIVO_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
