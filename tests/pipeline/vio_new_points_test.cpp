// VioModule's new visual points (vio_module.cpp "New points"): the scan is given in L, so a new
// point must be a scan point mapped through the posterior T_w_b * T_b_l (then moved onto its map
// plane). A LiDAR mounted off the body origin (T_b_l != I) must not shift the points by -t_b_l.

#include <algorithm>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "estimator/core/state.h"
#include "estimator/lidar/map/point_covariance.h"
#include "estimator/lidar/map/voxel_map.h"
#include "estimator/lidar/update/point_to_plane.h"
#include "estimator/pipeline/estimator_config.h"
#include "estimator/pipeline/estimator_stats.h"
#include "estimator/pipeline/vio_module.h"
#include "estimator/types/measurement.h"
#include "estimator/types/rig.h"

namespace omnilivo {
namespace {

// One camera at the body origin looking along body +x (x_c = -y_b, y_c = -z_b, z_c = x_b).
RigCalib frontCameraRig(const Eigen::Vector3d& t_b_l) {
  CameraCalib cam;
  cam.name = "cam_front";
  cam.width = 320;
  cam.height = 240;
  cam.fx = cam.fy = 160.0;
  cam.cx = 160.0;
  cam.cy = 120.0;
  cam.T_b_c.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  RigCalib rig;
  rig.cameras.push_back(cam);
  rig.lidar.T_b_l.translation() = t_b_l;
  return rig;
}

cv::Mat randomTexture(int width, int height, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> gray(20, 235);
  cv::Mat image(height, width, CV_8UC1);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) image.at<uint8_t>(v, u) = static_cast<uint8_t>(gray(rng));
  }
  return image;
}

TEST(VioModuleNewPoints, PointsAreScanPointsThroughTheLidarExtrinsic) {
  // In-plane LiDAR offset: with T_b_l's translation dropped the points would slide along the
  // wall (and still find its plane), so only their positions show the error.
  const Eigen::Vector3d t_b_l(0.0, 0.13, 0.21);
  const RigCalib rig = frontCameraRig(t_b_l);
  VisionConfig config;
  config.enabled = true;
  VioModule vio(config, rig);
  ASSERT_TRUE(vio.configWarning().empty()) << vio.configWarning();

  // The wall x = 2 m in W; the body at the origin (identity), so the LiDAR sits at t_b_l.
  const Eigen::Matrix3d cov = 1e-4 * Eigen::Matrix3d::Identity();
  std::vector<PointWithCov> wall_w;
  std::vector<ScanPoint> scan;
  for (double y = -1.5; y <= 1.5; y += 0.037) {
    for (double z = -1.1; z <= 1.1; z += 0.041) {
      const Eigen::Vector3d p_w(2.0, y, z);
      wall_w.push_back({p_w, cov});
      ScanPoint s;
      s.p_l = rig.lidar.T_b_l.inverse() * p_w;
      s.cov_l = cov;
      scan.push_back(s);
    }
  }
  VoxelMap map;
  map.insertScan(wall_w);

  MeasurementPacket packet;
  packet.t_sync_ns = 1'000'000'000;
  packet.t_prev_sync_ns = packet.t_sync_ns;
  CameraFrame frame;
  frame.cam_id = 0;
  frame.t_ns = packet.t_sync_ns;
  frame.gray = randomTexture(320, 240, 7);
  cv::merge(std::vector<cv::Mat>{frame.gray, frame.gray, frame.gray}, frame.rgb);
  packet.images.push_back(frame);

  const StateLayout layout(1);
  NavState x;
  x.t_ns = packet.t_sync_ns;
  x.tau = {1.0};
  Eigen::MatrixXd P = 1e-6 * Eigen::MatrixXd::Identity(layout.dim(), layout.dim());
  FrameStats stats;
  vio.processFrame(packet, scan, rig.lidar.T_b_l, /*frame_index=*/0, /*update=*/false, x, P, layout,
                   map, stats);

  ASSERT_GE(vio.visualMap().size(), 10);
  double worst = 0.0;
  vio.visualMap().forEach([&](int, const VisualPoint& pt) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const PointWithCov& q : wall_w)
      nearest = std::min(nearest, (q.p_w - pt.position_w()).norm());
    worst = std::max(worst, nearest);
  });
  // A new point is a scan point (moved onto its plane: here by ~0), not one 25 cm off.
  EXPECT_LT(worst, 1e-3) << "visual points are not at the scan points in W";
}

}  // namespace
}  // namespace omnilivo
