# Every directory under tests/ holding .cpp files becomes one GoogleTest executable named
# test_<path with _> (tests/io/bag -> test_io_bag), registered with ctest test by test; except
# tests/drawn, a library (drawn-scenario generators and the simulate-and-estimate runner) that
# tests/properties links.
file(GLOB_RECURSE _test_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*.cpp)
set(_test_dirs "")
foreach(_src ${_test_srcs})
  get_filename_component(_dir ${_src} DIRECTORY)
  list(APPEND _test_dirs ${_dir})
endforeach()
list(REMOVE_DUPLICATES _test_dirs)

set(_all_libs omnilivo_core omnilivo_lidar omnilivo_vision omnilivo_packets omnilivo_pipeline omnilivo_io
    omnilivo_rosbag omnilivo_validation)
if(TARGET omnilivo_sim)
  list(APPEND _all_libs omnilivo_sim)
  file(GLOB _drawn_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/drawn/*.cpp)
  add_library(omnilivo_test_drawn STATIC ${_drawn_srcs})
  target_link_libraries(omnilivo_test_drawn PUBLIC omnilivo_sim omnilivo_validation rapidcheck
                        GTest::gtest)
  target_compile_definitions(omnilivo_test_drawn PRIVATE
    OMNILIVO_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    OMNILIVO_BINARY_DIR="${CMAKE_BINARY_DIR}")
  if(OMNILIVO_TEST_OPT)
    target_compile_options(omnilivo_test_drawn PRIVATE $<$<CONFIG:Release>:${OMNILIVO_TEST_OPT}>)
  endif()
endif()

foreach(_dir ${_test_dirs})
  file(RELATIVE_PATH _rel ${CMAKE_SOURCE_DIR}/tests ${_dir})
  string(REPLACE "/" "_" _name "test_${_rel}")
  if(_rel STREQUAL "drawn")
    continue()
  endif()
  # Tests that drive the simulator exist only when it is built (OMNILIVO_BUILD_SIM).
  if(_rel MATCHES "^(sim|integration|bench|properties)(/|$)|/sim$" AND NOT TARGET omnilivo_sim)
    continue()
  endif()
  file(GLOB _srcs CONFIGURE_DEPENDS ${_dir}/*.cpp)
  # Link only the layer under test (and what it depends on), so building one test does not
  # build every library: tests/<layer>/... -> that layer's library.
  set(_libs ${_all_libs})
  if(_rel MATCHES "^core")
    set(_libs omnilivo_core)
  elseif(_rel MATCHES "^lidar")
    set(_libs omnilivo_lidar)
  elseif(_rel MATCHES "^vision")
    set(_libs omnilivo_vision)
  elseif(_rel MATCHES "^packets")
    set(_libs omnilivo_packets)
  elseif(_rel MATCHES "^pipeline")
    set(_libs omnilivo_validation)  # pipeline tests also use io (map, config) and validation/ate
  elseif(_rel MATCHES "^io/rosbag")
    set(_libs omnilivo_rosbag)
  elseif(_rel MATCHES "^io")
    set(_libs omnilivo_io)
  elseif(_rel MATCHES "^sim" AND TARGET omnilivo_sim)
    set(_libs omnilivo_sim)
  elseif(_rel MATCHES "^validation")
    set(_libs omnilivo_validation)
  elseif(_rel MATCHES "^properties")
    set(_libs omnilivo_test_drawn)  # drawn scenarios: simulator, estimator, validation/metrics
  endif()
  add_executable(${_name} ${_srcs})
  target_link_libraries(${_name} PRIVATE ${_libs} GTest::gtest GTest::gtest_main rapidcheck
                        rapidcheck_gtest Threads::Threads)
  target_compile_definitions(${_name} PRIVATE
    OMNILIVO_SHARED_DIR="${OMNILIVO_SHARED_DIR}"
    OMNILIVO_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    OMNILIVO_BINARY_DIR="${CMAKE_BINARY_DIR}")
  set_target_properties(${_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  # Test code at -O1 in Release (the libraries under test stay at -O3): most of a test file's
  # compile time is Eigen and RapidCheck template instantiation, which -O3 makes slower still.
  # The benchmarks keep the release flags: they time code in their own files.
  if(OMNILIVO_TEST_OPT AND NOT _rel MATCHES "bench")
    target_compile_options(${_name} PRIVATE $<$<CONFIG:Release>:${OMNILIVO_TEST_OPT}>)
  endif()
  if(OMNILIVO_TEST_PCH)
    # One precompiled header per test executable (their flags differ with the layer's
    # libraries): GoogleTest, RapidCheck and Eigen parsed once per target instead of once per
    # file. Off by default: a clean build is slower with it, as each target's files wait for its
    # large header.
    target_precompile_headers(${_name} PRIVATE <gtest/gtest.h> <rapidcheck.h>
                              <rapidcheck/gtest.h> <Eigen/Core> <Eigen/Geometry> <vector>
                              <string>)
  endif()
  gtest_discover_tests(${_name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${_rel}")
endforeach()

# test_validation_cli runs the `omnilivo` binary end to end: build it first.
if(TARGET test_validation_cli AND TARGET omnilivo)
  add_dependencies(test_validation_cli omnilivo)
endif()
# test_pipeline runs `omnilivo run` end to end as well.
if(TARGET test_pipeline AND TARGET omnilivo)
  add_dependencies(test_pipeline omnilivo)
endif()
# test_sim_sequence runs `omnilivo simulate` end to end as well.
if(TARGET test_sim_sequence AND TARGET omnilivo)
  add_dependencies(test_sim_sequence omnilivo)
endif()
