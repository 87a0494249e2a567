# The estimator's math and pipeline: Eigen and OpenCV only (docs/architecture.md).
omnilivo_library(omnilivo_types DIRS estimator/types DEPS Eigen3::Eigen opencv_core)
omnilivo_library(omnilivo_core DIRS estimator/core DEPS Eigen3::Eigen)
omnilivo_library(omnilivo_lidar DIRS estimator/lidar/map estimator/lidar/update
                 DEPS omnilivo_core omnilivo_types)
omnilivo_library(omnilivo_vision
                 DIRS estimator/vision/camera estimator/vision/image estimator/vision/map
                      estimator/vision/update
                 DEPS omnilivo_core omnilivo_types opencv_core opencv_imgproc)
omnilivo_library(omnilivo_packets DIRS estimator/packets DEPS omnilivo_types)
omnilivo_library(omnilivo_pipeline DIRS estimator/pipeline
                 DEPS omnilivo_core omnilivo_lidar omnilivo_vision omnilivo_packets)

# estimator/io: the only place that knows file formats.
omnilivo_library(omnilivo_io DIRS estimator/io DEPS omnilivo_pipeline yaml-cpp opencv_imgcodecs)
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
omnilivo_library(omnilivo_rosbag DIRS estimator/io/rosbag DEPS omnilivo_io omnilivo_rosbag_deps)
