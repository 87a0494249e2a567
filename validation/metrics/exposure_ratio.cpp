#include "validation/metrics/exposure_ratio.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <utility>

#include "estimator/io/csv.h"

namespace omnilivo {

ExposureRatioResult evaluateExposureRatios(const std::vector<ExposureFrame>& frames,
                                           const std::vector<ExposureTruthSample>& truth,
                                           const ExposureRatioCriteria& criteria) {
  std::map<std::pair<int, int64_t>, double> t_of;  // (cam, t_ns) -> t_c
  int num_cams = 0;
  for (const ExposureTruthSample& s : truth) {
    t_of[{s.cam_id, s.t_ns}] = s.exposure_ratio;
    num_cams = std::max(num_cams, s.cam_id + 1);
  }
  ExposureRatioResult out;
  std::vector<std::vector<double>> history(static_cast<size_t>(std::max(num_cams, 1)));
  std::vector<double> sum_abs(history.size(), 0.0);
  for (int c = 1; c < num_cams; ++c) out.cameras.push_back(CameraRatioError{c});
  for (const ExposureFrame& f : frames) {
    if (f.tau.size() < 2) continue;
    const auto r0 = t_of.find({0, f.t_ns});
    if (r0 == t_of.end() || !(r0->second > 0.0)) continue;
    const double tau_0 = f.tau[0];
    for (int c = 1; c < num_cams && c < static_cast<int>(f.tau.size()); ++c) {
      const auto rc = t_of.find({c, f.t_ns});
      if (rc == t_of.end() || !(rc->second > 0.0)) continue;
      const double tau_c = f.tau[static_cast<size_t>(c)];
      if (!(tau_0 > 0.0) || !(tau_c > 0.0) || !std::isfinite(tau_0) || !std::isfinite(tau_c)) {
        continue;
      }
      RatioCheck k;
      k.t_ns = f.t_ns;
      k.cam_id = c;
      k.expected = r0->second / rc->second;
      k.estimated = tau_c / tau_0;
      k.relative_error = k.estimated / k.expected - 1.0;
      if (c < static_cast<int>(f.ratio_log_std.size())) {
        k.log_std = f.ratio_log_std[static_cast<size_t>(c)];
      }
      std::vector<double>& h = history[static_cast<size_t>(c)];
      h.push_back(k.expected);
      bool steady = static_cast<int>(h.size()) > criteria.settle_frames;
      for (int j = 1; steady && j <= criteria.settle_frames; ++j) {
        steady = std::abs(h[h.size() - 1 - static_cast<size_t>(j)] / k.expected - 1.0) <
                 criteria.steady_tol;
      }
      // Without the std column every steady frame counts; a NaN std (unknown) does not.
      const bool observable = f.ratio_log_std.empty() || k.log_std <= criteria.max_log_std;
      k.checked = steady && observable;
      CameraRatioError& e = out.cameras[static_cast<size_t>(c - 1)];
      ++e.compared;
      if (k.checked) {
        const double a = std::abs(k.relative_error);
        ++e.checked;
        sum_abs[static_cast<size_t>(c)] += a;
        e.worst = e.checked == 1 ? a : std::max(e.worst, a);
        if (a <= criteria.tolerance) ++e.within;
      }
      out.checks.push_back(k);
    }
  }
  for (CameraRatioError& e : out.cameras) {
    if (e.checked > 0) e.mean_abs = sum_abs[static_cast<size_t>(e.cam_id)] / e.checked;
  }
  return out;
}

namespace {

/// "1;2.5;nan" -> {1, 2.5, NaN}; an empty cell gives {}. Errors name the file and line.
Result<std::vector<double>> splitDoubles(const CsvTable& t, size_t row, int column) {
  std::vector<double> out;
  const std::string& cell = t.cell(row, column);
  size_t start = 0;
  while (start <= cell.size() && !cell.empty()) {
    const size_t end = std::min(cell.find(';', start), cell.size());
    const std::string item = cell.substr(start, end - start);
    char* stop = nullptr;
    const double v = std::strtod(item.c_str(), &stop);
    if (item.empty() || stop == item.c_str() || *stop != '\0') {
      return Error{t.source() + ":" + std::to_string(t.lineOf(row)) + ": column '" +
                   t.names()[static_cast<size_t>(column)] + "': not a number list: '" + cell + "'"};
    }
    out.push_back(v);
    start = end + 1;
  }
  return out;
}

}  // namespace

Result<std::vector<ExposureFrame>> readExposureFrames(const std::string& path) {
  auto table = readCsv(path);
  if (!table) return Error{table.error()};
  auto t_ns = table->int64s("t_ns");
  if (!t_ns) return Error{t_ns.error()};
  const int tau_col = table->index("tau_per_cam");
  if (tau_col < 0) return Error{path + ": no column 'tau_per_cam'"};
  const int std_col = table->index("tau_ratio_log_std_per_cam");  // -1: no such column
  std::vector<ExposureFrame> out;
  for (size_t i = 0; i < table->rows(); ++i) {
    ExposureFrame f;
    f.t_ns = (*t_ns)[i];
    auto tau = splitDoubles(*table, i, tau_col);
    if (!tau) return Error{tau.error()};
    if (tau->empty()) continue;
    f.tau = std::move(*tau);
    if (std_col >= 0) {
      auto s = splitDoubles(*table, i, std_col);
      if (!s) return Error{s.error()};
      f.ratio_log_std = std::move(*s);
    }
    out.push_back(std::move(f));
  }
  return out;
}

Result<std::vector<ExposureTruthSample>> readExposureTruth(const std::string& path) {
  auto table = readCsv(path);
  if (!table) return Error{table.error()};
  auto cam = table->int64s("cam_id");
  if (!cam) return Error{cam.error()};
  auto t_ns = table->int64s("t_ns");
  if (!t_ns) return Error{t_ns.error()};
  auto ratio = table->doubles("exposure_ratio");
  if (!ratio) return Error{ratio.error()};
  std::vector<ExposureTruthSample> out;
  for (size_t i = 0; i < table->rows(); ++i) {
    if ((*cam)[i] < 0 || !((*ratio)[i] > 0.0)) {
      return Error{path + ":" + std::to_string(table->lineOf(i)) +
                   ": cam_id must be >= 0 and exposure_ratio > 0"};
    }
    out.push_back({static_cast<int>((*cam)[i]), (*t_ns)[i], (*ratio)[i]});
  }
  return out;
}

}  // namespace omnilivo
