# Every directory under tests/ holding .cpp files becomes one GoogleTest executable named
# test_<path with _> (tests/io/bag -> test_io_bag), registered with ctest test by test.
file(GLOB_RECURSE _test_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*.cpp)
set(_test_dirs "")
foreach(_src ${_test_srcs})
  get_filename_component(_dir ${_src} DIRECTORY)
  list(APPEND _test_dirs ${_dir})
endforeach()
list(REMOVE_DUPLICATES _test_dirs)

set(_all_libs omnilivo_core omnilivo_lidar omnilivo_vision omnilivo_estimator omnilivo_io
    omnilivo_rosbag omnilivo_validation)
if(TARGET omnilivo_sim)
  list(APPEND _all_libs omnilivo_sim)
endif()

foreach(_dir ${_test_dirs})
  file(RELATIVE_PATH _rel ${CMAKE_SOURCE_DIR}/tests ${_dir})
  string(REPLACE "/" "_" _name "test_${_rel}")
  file(GLOB _srcs CONFIGURE_DEPENDS ${_dir}/*.cpp)
  add_executable(${_name} ${_srcs})
  target_link_libraries(${_name} PRIVATE ${_all_libs} GTest::gtest GTest::gtest_main rapidcheck
                        rapidcheck_gtest)
  target_compile_definitions(${_name} PRIVATE
    OMNILIVO_SHARED_DIR="${OMNILIVO_SHARED_DIR}"
    OMNILIVO_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    OMNILIVO_BINARY_DIR="${CMAKE_BINARY_DIR}")
  set_target_properties(${_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${_name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${_rel}")
endforeach()
