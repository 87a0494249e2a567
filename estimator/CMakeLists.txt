# The estimator's math and pipeline: Eigen and OpenCV only (ARCHITECTURE.md, "Layers").
omnilivo_glob_library(omnilivo_core estimator/core Eigen3::Eigen)
omnilivo_glob_library(omnilivo_lidar estimator/lidar omnilivo_core)
omnilivo_glob_library(omnilivo_vision estimator/vision omnilivo_core opencv_core opencv_imgproc)
omnilivo_glob_library(omnilivo_estimator estimator omnilivo_core omnilivo_lidar omnilivo_vision)

# estimator/io: the only place that knows file formats.
omnilivo_glob_library(omnilivo_io estimator/io omnilivo_estimator yaml-cpp opencv_imgcodecs)
if(TARGET omnilivo_pcl_deps)
  # PUBLIC: estimator/io/map_io.cpp itself needs PCL's headers and OMNILIVO_HAVE_PCL.
  get_target_property(_io_type omnilivo_io TYPE)
  if(_io_type STREQUAL "INTERFACE_LIBRARY")
    target_link_libraries(omnilivo_io INTERFACE omnilivo_pcl_deps)
  else()
    target_link_libraries(omnilivo_io PUBLIC omnilivo_pcl_deps)
  endif()
endif()
# map_io.cpp defines PCL_NO_PRECOMPILE before PCL's headers, and is the one file that parses them:
# it compiles on its own, outside the unity batches.
set_source_files_properties(${CMAKE_SOURCE_DIR}/estimator/io/map_io.cpp PROPERTIES
                            SKIP_UNITY_BUILD_INCLUSION ON)
omnilivo_glob_library(omnilivo_rosbag estimator/io/rosbag omnilivo_io omnilivo_rosbag_deps)
