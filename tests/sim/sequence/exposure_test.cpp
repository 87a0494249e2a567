// Lights, exposure schedules and auto-exposure, seen both in exposure.csv and in the images the
// bag carries: a light dimmed to 0.25 darkens a fixed-exposure camera, an exposure step of 2x
// brightens its camera, and auto-exposure moves a badly exposed camera's mean to its target.

#include <map>
#include <utility>

#include <gtest/gtest.h>

#include "estimator/io/calibration_yaml.h"
#include "estimator/io/csv.h"
#include "estimator/io/rosbag/bag_reader.h"
#include "sim/sensors/image_formation.h"
#include "sim/sequence/sequence_writer.h"
#include "tests/sim/sequence/sequence_test_support.h"

namespace omnilivo {
namespace {

using sequence_test::loadScenario;
using sequence_test::tinyOptions;

constexpr double kAeTarget = 0.45 * 255.0;

/// corridor.yaml (the rig stands still for its first second) with compressed schedules: every
/// light 1 -> 0.25 between 0.15 and 0.25 s; cam_front 4 -> 8 ms at 0.5 s; cam_right
/// auto-exposes from a 4x underexposed start.
Scenario compressedIllumination() {
  Scenario s = loadScenario("corridor");
  for (const char* light : {"light_main", "light_corridor_west", "light_corridor_east",
                            "light_room_a", "light_room_b", "light_hall"}) {
    LightSchedule l;
    l.light = light;
    l.factor.keys = {{0.0, 1.0}, {0.15, 1.0}, {0.25, 0.25}};
    s.lighting.push_back(l);
  }
  EXPECT_EQ(s.rig.cameras.size(), 3u);
  s.rig.cameras[1].exposure_us_schedule = Schedule{};
  s.rig.cameras[1].exposure_us_schedule.step = true;
  s.rig.cameras[1].exposure_us_schedule.keys = {{0.0, 4000.0}, {0.5, 8000.0}};
  s.rig.cameras[2].auto_exposure = true;
  s.rig.cameras[2].exposure_us = 1000.0;
  s.rig.cameras[2].auto_exposure_target = 0.45;
  return s;
}

/// sum(after) / sum(before) over the pixels unclipped in both (the rig stands still).
double pixelRatio(const cv::Mat& before, const cv::Mat& after) {
  double sb = 0, sa = 0;
  for (int r = 0; r < before.rows; ++r) {
    for (int c = 0; c < before.cols; ++c) {
      const int b = before.at<uint8_t>(r, c), a = after.at<uint8_t>(r, c);
      if (b < 10 || b > 245 || a < 3 || a > 245) continue;
      sb += b;
      sa += a;
    }
  }
  return sb > 0 ? sa / sb : 0.0;
}

struct Row {
  double exposure_us = 0, mean = 0, factor_main = 0;
  bool ae = false;
  double bag_mean = -1;  // mean of the bag's image
  cv::Mat gray;
};

TEST(SequenceExposure, LightsScheduleAndAutoExposureInCsvAndImages) {
  const Scenario scenario = compressedIllumination();
  const std::string dir = sequence_test::makeTempDir();
  auto summary = writeSequence(scenario, tinyOptions(2.0), SequenceWriterOptions{}, dir);
  ASSERT_TRUE(summary.ok()) << summary.error();

  auto csv = readCsv(dir + "/exposure.csv");
  ASSERT_TRUE(csv.ok()) << csv.error();
  ASSERT_EQ(csv->rows(), 21u * 3u);
  ASSERT_TRUE(csv->has("factor_light_main")) << "light columns";
  ASSERT_TRUE(csv->has("factor_light_hall"));
  const auto t_ns = *csv->int64s("t_ns");
  const auto cam = *csv->int64s("cam_id");
  const auto exposure = *csv->doubles("exposure_us");
  const auto mean = *csv->doubles("mean_intensity");
  const auto factor = *csv->doubles("factor_light_main");
  const auto ae = *csv->int64s("auto_exposure");
  std::map<std::pair<int, int64_t>, Row> rows;  // (cam, trigger index)
  const int64_t t0 = tinyOptions().t0_ns;
  for (size_t i = 0; i < csv->rows(); ++i) {
    const int64_t k = (t_ns[i] - t0) / 100'000'000;
    rows[{static_cast<int>(cam[i]), k}] =
        Row{exposure[i], mean[i], factor[i], ae[i] == 1, -1.0, cv::Mat()};
  }

  auto messages = sequence_test::readWrittenSequence(dir);
  ASSERT_TRUE(messages.ok()) << messages.error();
  for (const BagMessage& m : *messages) {
    if (const auto* f = std::get_if<CameraFrame>(&m.measurement)) {
      Row& row = rows[{f->cam_id, (f->t_ns - t0) / 100'000'000}];
      row.bag_mean = meanIntensity(f->gray);
      row.gray = f->gray;
    }
  }

  for (const auto& [key, r] : rows) {
    const double t_s = 0.1 * static_cast<double>(key.second);
    ASSERT_EQ(r.bag_mean, r.mean) << "cam " << key.first << " t " << t_s;  // csv = the image
    EXPECT_EQ(r.factor_main, t_s <= 0.15 ? 1.0 : t_s >= 0.25 ? 0.25 : r.factor_main);
    EXPECT_EQ(r.ae, key.first == 2);
    if (key.first == 0) {
      EXPECT_EQ(r.exposure_us, 4000.0);
    } else if (key.first == 1) {
      EXPECT_EQ(r.exposure_us, t_s < 0.5 - 1e-9 ? 4000.0 : 8000.0) << t_s;
    }
  }
  auto at = [&](int cam, int64_t k) { return rows[std::make_pair(cam, k)]; };
  // The dimmed light darkens the fixed-exposure camera: 0.1 s vs 0.3 s, same pose.
  EXPECT_LT(at(0, 3).mean, 0.5 * at(0, 1).mean);
  EXPECT_NEAR(pixelRatio(at(0, 1).gray, at(0, 3).gray), 0.25, 0.01);
  // Twice the exposure: twice the intensity where nothing clips (0.4 s vs 0.5 s).
  EXPECT_NEAR(pixelRatio(at(1, 4).gray, at(1, 5).gray), 2.0, 0.02);
  EXPECT_GT(at(1, 5).mean, 1.5 * at(1, 4).mean);
  // Auto-exposure: from far below the target to near it, by raising the exposure time.
  const Row first = at(2, 0);
  const Row last = at(2, 20);
  EXPECT_GT(std::abs(first.mean - kAeTarget), 40.0);
  EXPECT_LT(std::abs(last.mean - kAeTarget), 0.25 * std::abs(first.mean - kAeTarget));
  EXPECT_EQ(first.exposure_us, 1000.0);
  EXPECT_GT(last.exposure_us, 2.0 * first.exposure_us);
}

}  // namespace
}  // namespace omnilivo
