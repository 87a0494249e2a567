// Eq. (18)'s T^(k) is the pose estimate of frame k: every observation the vision step adds (the
// reference patches of tracked points and of new points) must carry the camera pose of the
// state the frame ends with, the pose its scan is inserted into the LiDAR map at. With the map
// error held out of the VIO update (vision.model_map_error, tracked map epochs) the update runs
// on the map-relative prior and the state takes x̂ ⊞ A Δy, not the relative iterate x̂ ⊞ Δy;
// observations made at the iterate sit (I - A) Δy off the state each frame, the side cameras read
// the offset of the points from their references as a yaw, and on the corridor walk the cameras
// pull the estimate away from the truth.

#include <gtest/gtest.h>

#include <algorithm>
#include <optional>
#include <variant>

#include "estimator/packets/packet_builder.h"
#include "estimator/pipeline/estimator.h"
#include "estimator/pipeline/estimator_runner.h"
#include "estimator/vision/map/visual_map.h"
#include "tests/pipeline/room_livo_setup.h"
#include "tests/pipeline/synthetic_livo.h"

namespace omnilivo {
namespace {

using testing_lio::SyntheticLivo;

TEST(VioReferencePose, NewObservationsCarryTheStatePosteriorWithTheMapErrorHeldOut) {
  const SyntheticLivo seq(testing_lio::noisyRoom(3, 3.0));

  EstimatorConfig c = testing_lio::roomConfig(true);
  // The presets' map error: tracked epochs, held out of the VIO update as well.
  c.map.model_map_error = true;
  c.map.map_error_epochs = true;
  c.vision.model_map_error = true;

  const RigCalib& rig = seq.rig();
  PacketAssembler assembler(packetConfigFor(rig, c));
  Estimator estimator(c, rig);
  int frames_checked = 0, observations_checked = 0;
  double worst_m = 0.0, worst_rad = 0.0;
  auto check = [&](const MeasurementPacket& packet, const FrameResult& frame) {
    if (frame.stats.outcome != FrameOutcome::kUpdated || !frame.stats.vision.ran) return;
    if (frame.stats.vision.points == 0) return;  // no VIO update ran: nothing to compare
    ++frames_checked;
    Eigen::Isometry3d T_w_b = Eigen::Isometry3d::Identity();
    T_w_b.linear() = frame.state.R_w_b;
    T_w_b.translation() = frame.state.p_w;
    estimator.vision()->visualMap().forEach([&](int, const VisualPoint& pt) {
      for (const VisualObservation& obs : pt.observations()) {
        if (obs.t_ns != packet.t_sync_ns) continue;
        const Eigen::Isometry3d T_c_w =
            (T_w_b * rig.cameras[static_cast<size_t>(obs.cam_id)].T_b_c).inverse();
        const Eigen::Isometry3d d = T_c_w * obs.T_c_w.inverse();
        worst_m = std::max(worst_m, d.translation().norm());
        worst_rad = std::max(worst_rad, Eigen::AngleAxisd(d.linear()).angle());
        ++observations_checked;
      }
    });
  };
  for (const SensorMeasurement& m : seq.stream()) {
    if (const auto* imu = std::get_if<ImuSample>(&m)) assembler.pushImu(*imu);
    if (const auto* scan = std::get_if<LidarScan>(&m)) assembler.pushScan(*scan);
    if (const auto* image = std::get_if<CameraFrame>(&m)) assembler.pushImage(*image);
    while (std::optional<MeasurementPacket> packet = assembler.pop()) {
      check(*packet, estimator.processPacket(*packet));
    }
  }
  ASSERT_GT(frames_checked, 5);
  ASSERT_GT(observations_checked, 100);
  // The same pose (to rounding), not the relative iterate (0.4 mm and 0.7 mrad away without it).
  EXPECT_LT(worst_m, 1e-9) << observations_checked << " observations in " << frames_checked
                           << " frames";
  EXPECT_LT(worst_rad, 1e-9);
}

}  // namespace
}  // namespace omnilivo
