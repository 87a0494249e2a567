# validation: composes sim + estimator + io; owns the CLI.
set(_val_deps omnilivo_pipeline omnilivo_io omnilivo_rosbag nlohmann_json::nlohmann_json)
if(TARGET omnilivo_sim)
  list(APPEND _val_deps omnilivo_sim)
endif()
omnilivo_library(omnilivo_validation DIRS validation/metrics validation/suite DEPS ${_val_deps})

file(GLOB _cli_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/validation/cli/*.cpp)
if(_cli_srcs)
  add_executable(omnilivo ${_cli_srcs})
  target_link_libraries(omnilivo PRIVATE omnilivo_validation CLI11::CLI11)
  if(TARGET omnilivo_sim)
    target_compile_definitions(omnilivo PRIVATE OMNILIVO_HAVE_SIM=1)
  endif()
  # The suite command finds validation/report/make_report.py in the source tree.
  target_compile_definitions(omnilivo PRIVATE OMNILIVO_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  set_target_properties(omnilivo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endif()
