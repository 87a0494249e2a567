// The exposure-ratio evaluation of the suites and of VioIntegration
// (validation/metrics/exposure_ratio.h): known errors are measured exactly, frames after a step and
// unobservable frames are not checked, a common factor on every tau of a frame (illumination, the
// exposure gauge) changes nothing, and the readers parse `omnilivo run` / `omnilivo simulate` files
// or name the bad line.

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "tests/validation/test_support.h"
#include "validation/metrics/exposure_ratio.h"

namespace omnilivo {
namespace {

using test::ScratchDir;
using test::writeText;

constexpr int64_t kFrameNs = 100'000'000;

/// n frames of two cameras: camera 1's true exposure ratio t_1(k), camera 0's 1; the estimate
/// tau_1 / tau_0 = (1 / t_1) (1 + bias(k)), std as given.
struct TwoCameras {
  std::vector<ExposureFrame> frames;
  std::vector<ExposureTruthSample> truth;
};

TwoCameras makeTwoCameras(int n, double (*t1)(int), double (*bias)(int), double (*log_std)(int)) {
  TwoCameras s;
  for (int k = 0; k < n; ++k) {
    const int64_t t = k * kFrameNs;
    s.truth.push_back({0, t, 1.0});
    s.truth.push_back({1, t, t1(k)});
    s.frames.push_back({t, {2.0, 2.0 / t1(k) * (1.0 + bias(k))}, {0.0, log_std(k)}});
  }
  return s;
}

TEST(ExposureRatio, ConstantBiasIsMeasuredOnTheSteadyObservableFrames) {
  const TwoCameras s = makeTwoCameras(
      40, [](int) { return 0.5; }, [](int) { return 0.03; }, [](int) { return 0.02; });
  const ExposureRatioResult r = evaluateExposureRatios(s.frames, s.truth);
  ASSERT_EQ(r.cameras.size(), 1u);
  const CameraRatioError& e = r.cameras[0];
  EXPECT_EQ(e.cam_id, 1);
  EXPECT_EQ(e.compared, 40);
  EXPECT_EQ(e.checked, 40 - 5);  // the first 5 frames have no steady history yet
  EXPECT_NEAR(e.mean_abs, 0.03, 1e-12);
  EXPECT_NEAR(e.worst, 0.03, 1e-12);
  EXPECT_EQ(e.within, e.checked);
  ASSERT_EQ(r.checks.size(), 40u);
  EXPECT_NEAR(r.checks[10].expected, 2.0, 1e-12);
  EXPECT_NEAR(r.checks[10].estimated, 2.0 * 1.03, 1e-12);
}

TEST(ExposureRatio, StepsAndUnobservableFramesAreNotChecked) {
  // A 2x exposure step at frame 20; a large error only in the 5 frames after it and while the
  // ratio is not observable (std 0.7, frames < 10): neither is checked.
  const TwoCameras s = makeTwoCameras(
      40, [](int k) { return k < 20 ? 1.0 : 2.0; },
      [](int k) { return (k >= 20 && k < 25) || k < 10 ? 0.4 : 0.01; },
      [](int k) { return k < 10 ? 0.7 : 0.03; });
  const ExposureRatioResult r = evaluateExposureRatios(s.frames, s.truth);
  const CameraRatioError& e = r.cameras[0];
  EXPECT_EQ(e.checked, 40 - 10 - 5);
  EXPECT_NEAR(e.mean_abs, 0.01, 1e-12);
  EXPECT_EQ(e.within, e.checked);
  for (const RatioCheck& k : r.checks) {
    const int frame = static_cast<int>(k.t_ns / kFrameNs);
    EXPECT_EQ(k.checked, frame >= 10 && !(frame >= 20 && frame < 25)) << frame;
  }
  // Without the std column in frames.csv the unobservable frames count.
  TwoCameras old = s;
  for (ExposureFrame& f : old.frames) f.ratio_log_std.clear();
  EXPECT_EQ(evaluateExposureRatios(old.frames, old.truth).cameras[0].checked, 40 - 5 - 5);
  // A NaN std is not known to be observable.
  TwoCameras unknown = s;
  for (ExposureFrame& f : unknown.frames) f.ratio_log_std[1] = std::nan("");
  EXPECT_EQ(evaluateExposureRatios(unknown.frames, unknown.truth).cameras[0].checked, 0);
}

TEST(ExposureRatio, FramesWithoutTruthOrWithBadTausAreSkipped) {
  TwoCameras s = makeTwoCameras(
      12, [](int) { return 1.0; }, [](int) { return 0.0; }, [](int) { return 0.0; });
  s.frames[3].tau[0] = 0.0;
  s.frames[4].tau[1] = std::nan("");
  s.frames[5].t_ns += 1;  // no truth at that time
  s.frames[6].tau.resize(1);
  const ExposureRatioResult r = evaluateExposureRatios(s.frames, s.truth);
  EXPECT_EQ(r.cameras[0].compared, 12 - 4);
  EXPECT_TRUE(evaluateExposureRatios({}, {}).cameras.empty());
}

// A common factor on every tau of a frame (a global illumination change, the exposure gauge)
// cancels: the evaluation is unchanged, and the measured error is |est / true - 1| exactly.
RC_GTEST_PROP(ExposureRatioProperty, CommonFactorsCancelAndErrorsAreExact, ()) {
  const int n = *rc::gen::inRange(8, 40);
  const int cams = *rc::gen::inRange(2, 5);
  std::vector<ExposureTruthSample> truth;
  std::vector<ExposureFrame> frames, scaled;
  std::vector<std::vector<double>> rel(static_cast<size_t>(cams));
  for (int k = 0; k < n; ++k) {
    const int64_t t = k * kFrameNs;
    std::vector<double> t_c, tau;
    for (int c = 0; c < cams; ++c) t_c.push_back(*rc::gen::inRange(25, 400) * 0.01);
    for (int c = 0; c < cams; ++c) truth.push_back({c, t, t_c[static_cast<size_t>(c)]});
    const double tau_0 = *rc::gen::inRange(10, 500) * 0.01;
    tau.push_back(tau_0);
    for (int c = 1; c < cams; ++c) {
      const double e = *rc::gen::inRange(-20, 21) * 0.01;
      rel[static_cast<size_t>(c)].push_back(e);
      tau.push_back(tau_0 * t_c[0] / t_c[static_cast<size_t>(c)] * (1.0 + e));
    }
    frames.push_back({t, tau, std::vector<double>(static_cast<size_t>(cams), 0.0)});
    const double f = *rc::gen::inRange(10, 1000) * 0.01;
    for (double& v : tau) v *= f;
    scaled.push_back({t, tau, std::vector<double>(static_cast<size_t>(cams), 0.0)});
  }
  ExposureRatioCriteria all;
  all.settle_frames = 0;  // every frame checked
  const ExposureRatioResult a = evaluateExposureRatios(frames, truth, all);
  const ExposureRatioResult b = evaluateExposureRatios(scaled, truth, all);
  RC_ASSERT(static_cast<int>(a.cameras.size()) == cams - 1);
  RC_ASSERT(a.checks.size() == b.checks.size());
  for (size_t i = 0; i < a.checks.size(); ++i) {
    RC_ASSERT(std::abs(a.checks[i].relative_error - b.checks[i].relative_error) < 1e-12);
  }
  for (const CameraRatioError& e : a.cameras) {
    const std::vector<double>& r = rel[static_cast<size_t>(e.cam_id)];
    double sum = 0.0, worst = 0.0;
    int surely_within = 0, maybe_within = 0;  // |x| at exactly 5% may round either way
    for (double x : r) {
      sum += std::abs(x);
      worst = std::max(worst, std::abs(x));
      if (std::abs(x) < 0.05 - 1e-9) ++surely_within;
      if (std::abs(x) <= 0.05 + 1e-9) ++maybe_within;
    }
    RC_ASSERT(e.checked == n);
    RC_ASSERT(std::abs(e.mean_abs - sum / n) < 1e-12);
    RC_ASSERT(std::abs(e.worst - worst) < 1e-12);
    RC_ASSERT(e.within >= surely_within && e.within <= maybe_within);
  }
}

TEST(ExposureRatio, ReadersParseRunAndSimulatorFiles) {
  ScratchDir dir;
  writeText(dir.file("frames.csv"),
            "frame,t_ns,tau_per_cam,tau_ratio_log_std_per_cam\n"
            "0,100,\"\",\"\"\n"
            "1,200,\"1;0.5;2\",\"0;0.7;nan\"\n");
  auto frames = readExposureFrames(dir.file("frames.csv"));
  ASSERT_TRUE(frames.ok()) << frames.error();
  ASSERT_EQ(frames->size(), 1u);  // the row without taus is left out
  EXPECT_EQ((*frames)[0].t_ns, 200);
  EXPECT_EQ((*frames)[0].tau, (std::vector<double>{1.0, 0.5, 2.0}));
  ASSERT_EQ((*frames)[0].ratio_log_std.size(), 3u);
  EXPECT_TRUE(std::isnan((*frames)[0].ratio_log_std[2]));

  writeText(dir.file("old.csv"), "frame,t_ns,tau_per_cam\n0,5,\"1;1\"\n");
  auto old = readExposureFrames(dir.file("old.csv"));
  ASSERT_TRUE(old.ok()) << old.error();
  EXPECT_TRUE((*old)[0].ratio_log_std.empty());

  writeText(dir.file("bad.csv"), "frame,t_ns,tau_per_cam\n0,5,\"1;x\"\n");
  auto bad = readExposureFrames(dir.file("bad.csv"));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("bad.csv:2"), std::string::npos) << bad.error();
  EXPECT_NE(bad.error().find("tau_per_cam"), std::string::npos) << bad.error();
  EXPECT_FALSE(readExposureFrames(dir.file("missing.csv")).ok());

  writeText(dir.file("exposure.csv"),
            "t_ns,t_s,camera,cam_id,exposure_us,exposure_ratio\n"
            "100,1e-7,cam_left,0,4000,1\n100,1e-7,cam_front,1,8000,2\n");
  auto truth = readExposureTruth(dir.file("exposure.csv"));
  ASSERT_TRUE(truth.ok()) << truth.error();
  ASSERT_EQ(truth->size(), 2u);
  EXPECT_EQ((*truth)[1].cam_id, 1);
  EXPECT_DOUBLE_EQ((*truth)[1].exposure_ratio, 2.0);
  writeText(dir.file("neg.csv"), "t_ns,cam_id,exposure_ratio\n100,0,-1\n");
  auto neg = readExposureTruth(dir.file("neg.csv"));
  ASSERT_FALSE(neg.ok());
  EXPECT_NE(neg.error().find("neg.csv:2"), std::string::npos) << neg.error();
}

}  // namespace
}  // namespace omnilivo
