# The estimator's math and pipeline: Eigen and OpenCV only (ARCHITECTURE.md, "Layers").
omnilivo_glob_library(omnilivo_core estimator/core Eigen3::Eigen)
omnilivo_glob_library(omnilivo_lidar estimator/lidar omnilivo_core)
omnilivo_glob_library(omnilivo_vision estimator/vision omnilivo_core opencv_core opencv_imgproc)
omnilivo_glob_library(omnilivo_estimator estimator omnilivo_core omnilivo_lidar omnilivo_vision)

# estimator/io: the only place that knows file formats.
omnilivo_glob_library(omnilivo_io estimator/io omnilivo_estimator yaml-cpp opencv_imgcodecs)
if(TARGET omnilivo_pcl_deps)
  target_link_libraries(omnilivo_io INTERFACE omnilivo_pcl_deps)
endif()
omnilivo_glob_library(omnilivo_rosbag estimator/io/rosbag omnilivo_io omnilivo_rosbag_deps)
