#include "sim/sequence/sequence_truth_writer.h"

#include <optional>
#include <utility>

#include "estimator/io/csv.h"
#include "estimator/io/tum.h"

namespace omnilivo {

struct TruthWriter::Impl {
  std::vector<std::string> camera_names;
  std::optional<TumWriter> tum;
  std::optional<CsvWriter> state, exposure;
};

namespace {

std::vector<std::string> stateHeader() {
  return {"t_ns", "t_s", "px", "py", "pz",  "qx",  "qy",  "qz",  "qw",  "vx", "vy",
          "vz",   "wx",  "wy", "wz", "bgx", "bgy", "bgz", "bax", "bay", "baz"};
}

std::vector<std::string> exposureHeader(const std::vector<std::string>& lights) {
  std::vector<std::string> h = {"t_ns",          "t_s",           "camera",
                                "cam_id",        "exposure_us",   "exposure_ratio",
                                "auto_exposure", "mean_intensity"};
  for (const std::string& l : lights) h.push_back("factor_" + l);
  return h;
}

}  // namespace

Result<std::unique_ptr<TruthWriter>> TruthWriter::open(
    const std::string& dir, std::vector<std::string> camera_names,
    const std::vector<std::string>& light_names) {
  auto impl = std::make_unique<Impl>();
  impl->camera_names = std::move(camera_names);
  Result<TumWriter> tum = TumWriter::open(dir + "/groundtruth.tum");
  if (!tum.ok()) return Error{tum.error()};
  impl->tum.emplace(std::move(tum).value());
  Result<CsvWriter> state = CsvWriter::open(dir + "/groundtruth_state.csv", stateHeader());
  if (!state.ok()) return Error{state.error()};
  impl->state.emplace(std::move(state).value());
  Result<CsvWriter> exposure = CsvWriter::open(dir + "/exposure.csv", exposureHeader(light_names));
  if (!exposure.ok()) return Error{exposure.error()};
  impl->exposure.emplace(std::move(exposure).value());
  return std::unique_ptr<TruthWriter>(new TruthWriter(std::move(impl)));
}

TruthWriter::TruthWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

TruthWriter::~TruthWriter() { (void)close(); }

Status TruthWriter::appendImu(const ImuTruth& t) {
  Status s = impl_->tum->append(StampedPose{t.t_ns, t.T_w_b});
  if (!s.ok()) return s;
  const Eigen::Vector3d& p = t.T_w_b.translation();
  const Eigen::Quaterniond q(t.T_w_b.linear());
  s = impl_->state->writeRow({static_cast<long long>(t.t_ns),
                              static_cast<double>(t.t_ns) * 1e-9,
                              p.x(),
                              p.y(),
                              p.z(),
                              q.x(),
                              q.y(),
                              q.z(),
                              q.w(),
                              t.v_w.x(),
                              t.v_w.y(),
                              t.v_w.z(),
                              t.omega_b.x(),
                              t.omega_b.y(),
                              t.omega_b.z(),
                              t.gyro_bias.x(),
                              t.gyro_bias.y(),
                              t.gyro_bias.z(),
                              t.accel_bias.x(),
                              t.accel_bias.y(),
                              t.accel_bias.z()});
  if (s.ok()) ++imu_rows_;
  return s;
}

Status TruthWriter::appendCamera(const CameraTruth& t) {
  const std::string name =
      t.cam_id >= 0 && static_cast<size_t>(t.cam_id) < impl_->camera_names.size()
          ? impl_->camera_names[static_cast<size_t>(t.cam_id)]
          : "cam" + std::to_string(t.cam_id);
  std::vector<CsvCell> row = {static_cast<long long>(t.t_ns),
                              static_cast<double>(t.t_ns) * 1e-9,
                              name,
                              t.cam_id,
                              t.exposure_us,
                              t.exposure_ratio,
                              t.auto_exposure ? 1 : 0,
                              t.mean_intensity};
  for (double f : t.light_factors) row.emplace_back(f);
  Status s = impl_->exposure->writeRow(row);
  if (s.ok()) ++camera_rows_;
  return s;
}

Status TruthWriter::close() {
  if (!impl_) return Status::success();
  Status first;
  auto keep = [&first](Status s) {
    if (first.ok() && !s.ok()) first = std::move(s);
  };
  if (impl_->tum) keep(impl_->tum->close());
  if (impl_->state) keep(impl_->state->close());
  if (impl_->exposure) keep(impl_->exposure->close());
  return first;
}

std::vector<std::string> TruthWriter::paths() const {
  return {impl_->tum->path(), impl_->state->path(), impl_->exposure->path()};
}

}  // namespace omnilivo
