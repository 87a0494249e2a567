# libFuzzer targets (ci/fuzz.sh runs them). Each fuzz/<name>_fuzzer.cpp is one executable
# <name>_fuzzer whose entry point lives in a header fuzz/entries/<name>.h, so that
# tests/fuzz_regressions replays the same code in an ordinary (gcc) ctest run.
# The project's libraries are compiled with the fuzzer's instrumentation
# (-fsanitize=fuzzer-no-link,address,undefined); only the executables link libFuzzer.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(STATUS "fuzz/: libFuzzer targets need clang (the C++ compiler is "
                 "${CMAKE_CXX_COMPILER_ID}); configure with -DCMAKE_CXX_COMPILER=clang++ "
                 "-DCMAKE_C_COMPILER=clang. No fuzz targets.")
  return()
endif()

set(_san -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
set(_fuzz_libs omnilivo_core omnilivo_lidar omnilivo_vision omnilivo_packets omnilivo_pipeline omnilivo_io
    omnilivo_rosbag)
if(TARGET omnilivo_sim)
  list(APPEND _fuzz_libs omnilivo_sim)
endif()
foreach(_lib ${_fuzz_libs})
  get_target_property(_type ${_lib} TYPE)
  if(NOT _type STREQUAL "INTERFACE_LIBRARY")
    target_compile_options(${_lib} PRIVATE -fsanitize=fuzzer-no-link ${_san})
    # Whatever links an instrumented library needs the sanitizer runtimes.
    target_link_options(${_lib} INTERFACE -fsanitize=address,undefined)
  endif()
endforeach()

# name -> libraries it needs
set(_deps_bag omnilivo_rosbag)
set(_deps_decoders omnilivo_rosbag)
set(_deps_calib_yaml omnilivo_io)
set(_deps_config_yaml omnilivo_io)
set(_deps_tum omnilivo_io)
set(_deps_csv omnilivo_io)
set(_deps_estimator omnilivo_pipeline)
set(_deps_scenario_yaml omnilivo_sim)
set(_deps_mujoco_scene omnilivo_sim)

file(GLOB _fuzzers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzzer.cpp)
set(_built "")
foreach(_src ${_fuzzers})
  get_filename_component(_target ${_src} NAME_WE)
  string(REGEX REPLACE "_fuzzer$" "" _name ${_target})
  set(_deps ${_deps_${_name}})
  if(NOT _deps)
    message(FATAL_ERROR "fuzz/CMakeLists.txt: no libraries listed for ${_target}")
  endif()
  set(_missing FALSE)
  foreach(_d ${_deps})
    if(NOT TARGET ${_d})
      set(_missing TRUE)
    endif()
  endforeach()
  if(_missing)
    message(STATUS "fuzz/: ${_target} skipped (needs ${_deps}; OMNILIVO_BUILD_SIM=OFF?)")
    continue()
  endif()
  add_executable(${_target} ${_src})
  target_link_libraries(${_target} PRIVATE ${_deps})
  target_compile_options(${_target} PRIVATE -fsanitize=fuzzer ${_san})
  target_link_options(${_target} PRIVATE -fsanitize=fuzzer ${_san})
  set_target_properties(${_target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  list(APPEND _built ${_target})
endforeach()
add_custom_target(omnilivo_fuzzers DEPENDS ${_built})
message(STATUS "fuzz/: libFuzzer targets: ${_built}")
