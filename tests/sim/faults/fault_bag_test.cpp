// corrupt_message: the written bag holds one extra, truncated message per fault on its topic;
// BagReader skips each with a count and decodes everything else as in the clean bag. And the
// estimator, run in-process on a black-camera stream, reports the images it rejected.
#include <gtest/gtest.h>

#include "estimator/io/estimator_config_yaml.h"
#include "estimator/io/rosbag/bag_reader.h"
#include "estimator/pipeline/estimator_runner.h"
#include "sim/sequence/sequence_writer.h"
#include "tests/sim/faults/fault_test_support.h"

namespace omnilivo::fault_test {
namespace {

ScenarioFault corrupt(const std::string& topic, double at_s) {
  ScenarioFault f;
  f.type = FaultType::kCorruptMessage;
  f.topic = topic;
  f.at_s = at_s;
  return f;
}

struct BagCounts {
  std::map<std::string, TopicReadStats> topics;
  std::string error;
};

BagCounts readAll(const std::string& path) {
  BagCounts out;
  auto reader = BagReader::open(path);
  if (!reader.ok()) return out.error = reader.error(), out;
  BagReadOptions options;
  options.log = [](const std::string&) {};
  auto stream = reader->read(options);
  if (!stream.ok()) return out.error = stream.error(), out;
  while (stream->next()) {
  }
  if (stream->failed()) out.error = stream->error();
  out.topics = stream->stats().topics;
  return out;
}

TEST(FaultBag, CorruptMessagesAreInTheBagAndTheReaderSkipsThemWithACount) {
  const std::string clean_dir = makeTempDir(), faulted_dir = makeTempDir();
  Scenario s = loadTurning();
  const SequenceOptions options = small(1.2);
  auto clean = writeSequence(s, options, SequenceWriterOptions{}, clean_dir);
  ASSERT_TRUE(clean.ok()) << clean.error();
  s.faults = {corrupt("/livox/lidar", 0.75), corrupt("/livox/imu", 0.5),
              corrupt("/cam_front/image", 1.0), corrupt("/livox/imu", 5.0)};  // the last: too late
  auto faulted = writeSequence(s, options, SequenceWriterOptions{}, faulted_dir);
  ASSERT_TRUE(faulted.ok()) << faulted.error();
  EXPECT_EQ(faulted->corrupt_messages, 3);

  const BagCounts a = readAll(clean_dir + "/sequence.bag");
  const BagCounts b = readAll(faulted_dir + "/sequence.bag");
  ASSERT_EQ(a.error, "");
  ASSERT_EQ(b.error, "");
  ASSERT_EQ(a.topics.size(), b.topics.size());
  for (const auto& [topic, stats] : a.topics) {
    const TopicReadStats& f = b.topics.at(topic);
    EXPECT_EQ(stats.skipped_malformed, 0u) << topic;
    EXPECT_EQ(f.decoded, stats.decoded) << topic;  // the real messages are all there
    const bool corrupted =
        topic == "/livox/lidar" || topic == "/livox/imu" || topic == "/cam_front/image";
    EXPECT_EQ(f.skipped_malformed, corrupted ? 1u : 0u) << topic;
    if (corrupted) {
      EXPECT_NE(f.first_error, "") << topic;
    }
  }
  EXPECT_EQ(b.topics.size(), 5u);  // imu, lidar, three cameras
}

TEST(FaultBag, UnknownCorruptTopicIsAnErrorNamingIt) {
  Scenario s = loadTurning();
  s.faults = {corrupt("/no/such/topic", 0.5)};
  auto r = writeSequence(s, small(0.3, false), SequenceWriterOptions{}, makeTempDir());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("faults[0].topic"), std::string::npos) << r.error();
  EXPECT_NE(r.error().find("/no/such/topic"), std::string::npos) << r.error();
  EXPECT_NE(r.error().find("/livox/lidar"), std::string::npos) << r.error();  // lists the topics
}

// The estimator in-process on the black-camera stream: the black frames are rejected and counted,
// and the run keeps going with the other cameras.
TEST(FaultPipeline, EstimatorRejectsBlackImagesCountsThemAndKeepsGoing) {
  Scenario s = loadTurning();
  ScenarioFault black;
  black.type = FaultType::kCameraBlack;
  black.camera = 1;
  black.start_s = 1.45;
  black.duration_s = 0.5;  // triggers 1.5 .. 1.9: 5 frames
  s.faults = {black};
  auto sim = SequenceSimulator::create(s, small(2.5));
  ASSERT_TRUE(sim.ok()) << sim.error();
  auto config =
      loadEstimatorConfig(std::string(OMNILIVO_SOURCE_DIR) + "/estimator/config/default.yaml");
  ASSERT_TRUE(config.ok()) << config.error();
  config->vision.enabled = true;
  int64_t rejected_in_window = 0, frames_with_vision = 0;
  const int64_t t0 = (*sim)->t_begin_ns();
  const RunSummary summary =
      runEstimator((*sim)->asSource(), (*sim)->rig(), *config, [&](const FrameResult& frame) {
        const double t_s = (frame.stats.t_ns - t0) * 1e-9;
        if (frame.stats.vision.ran) ++frames_with_vision;
        if (t_s > 1.45 && t_s < 1.95) {
          rejected_in_window += frame.stats.vision.images_rejected;
        } else {
          EXPECT_EQ(frame.stats.vision.images_rejected, 0) << "frame at " << t_s;
        }
        return true;
      });
  ASSERT_TRUE((*sim)->error().empty()) << (*sim)->error();
  EXPECT_EQ((*sim)->fault_stats().images_black, 5);
  EXPECT_GT(summary.estimator.poses(), 10);
  EXPECT_GT(frames_with_vision, 5);
  // Every black image that reached the vision step was rejected and is in the report.
  EXPECT_GT(rejected_in_window, 0);
  EXPECT_LE(rejected_in_window, 5);
  EXPECT_EQ(summary.estimator.images_rejected, rejected_in_window);
  EXPECT_NE(formatReport(summary.estimator).find("images rejected (vision)"), std::string::npos);
}

}  // namespace
}  // namespace omnilivo::fault_test
