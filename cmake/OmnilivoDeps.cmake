# Finds every dependency (Debian 12 packages, see ../shared/DEPENDENCIES.md and ci/install-deps.sh)
# and wraps the ones without CMake targets into INTERFACE targets.
include(OmnilivoTargets)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

if(OMNILIVO_BUILD_TESTS)
  find_package(GTest REQUIRED)
  find_package(rapidcheck REQUIRED)
  include(GoogleTest)
endif()
if(OMNILIVO_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# The development data folder beside the repository (../shared: the paper and third-party test
# data); the tests that need it skip when it is absent.
get_filename_component(_shared_default "${CMAKE_SOURCE_DIR}/../shared" ABSOLUTE)
set(OMNILIVO_SHARED_DIR "${_shared_default}" CACHE PATH "The ../shared data folder")

# PCL: only for PCD/PLY export; kept in few translation units because its headers are slow.
find_package(PCL 1.13 QUIET COMPONENTS common io)
if(PCL_FOUND)
  add_library(omnilivo_pcl_deps INTERFACE)
  target_include_directories(omnilivo_pcl_deps SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
  target_link_libraries(omnilivo_pcl_deps INTERFACE ${PCL_LIBRARIES})
  target_compile_definitions(omnilivo_pcl_deps INTERFACE OMNILIVO_HAVE_PCL=1)
endif()

# ROS1 bags through Debian's rosbag_storage, no ROS install: headers pull ROS2-packaged pluginlib.
add_library(omnilivo_rosbag_deps INTERFACE)
target_include_directories(omnilivo_rosbag_deps SYSTEM INTERFACE
  /usr/include/pluginlib /usr/include/class_loader /usr/include/rcpputils /usr/include/rcutils
  /usr/include/ament_index_cpp)
target_link_libraries(omnilivo_rosbag_deps INTERFACE
  rosbag_storage roslz4 rostime roscpp_serialization cpp_common console_bridge boost_filesystem)

# Simulator: MuJoCo (scenes, kinematics, rendering), OSMesa (headless GL), Embree (LiDAR rays).
if(OMNILIVO_BUILD_SIM)
  find_package(mujoco REQUIRED)
  find_package(embree 3 REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
  add_library(omnilivo_sim_deps INTERFACE)
  target_link_libraries(omnilivo_sim_deps INTERFACE mujoco::mujoco embree PkgConfig::OSMESA)
endif()
