#include "validation/metrics/covariance_csv.h"

#include <cmath>
#include <cstdio>

#include "estimator/io/csv.h"
#include "estimator/pipeline/frame_log.h"

namespace omnilivo {
namespace {

constexpr double kSymmetryTolerance = 1e-6;  // relative to the block's largest |entry|

// "pos_xy" -> the cell (0, 1) of the block named "pos".
std::string cellName(const char* block, int r, int c) {
  const char* axes = "xyz";
  return std::string(block) + "_" + axes[r] + axes[c];
}

Status checkSymmetric(const Eigen::Matrix3d& P, const std::string& where) {
  if (!P.allFinite()) return Status::success();
  const double scale = P.cwiseAbs().maxCoeff();
  const double asym = (P - P.transpose()).cwiseAbs().maxCoeff();
  if (asym > kSymmetryTolerance * scale) {
    char buf[96];
    std::snprintf(buf, sizeof(buf), " is not symmetric (|P - P^T| max %.3g, |P| max %.3g)", asym,
                  scale);
    return Error{where + buf};
  }
  return Status::success();
}

}  // namespace

Result<PoseCovarianceLog> readCovarianceCsv(const std::string& path) {
  auto table = readCsv(path);
  if (!table) return Error{table.error()};
  for (const std::string& name : covarianceLogHeader()) {
    if (!table->has(name)) {
      return Error{path + ": column '" + name + "' missing (expected the covariance.csv of " +
                   "`omnilivo run`: t_ns, pos_xx..pos_zz, rot_xx..rot_zz)"};
    }
  }
  auto t_ns = table->int64s("t_ns");
  if (!t_ns) return Error{t_ns.error()};
  PoseCovarianceLog log(table->rows());
  for (size_t i = 0; i < log.size(); ++i) log[i].t_ns = (*t_ns)[i];
  for (const char* block : {"pos", "rot"}) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        auto column = table->doubles(cellName(block, r, c), /*allow_non_finite=*/true);
        if (!column) return Error{column.error()};
        for (size_t i = 0; i < log.size(); ++i) {
          Eigen::Matrix3d& P = std::string(block) == "pos" ? log[i].P_pos : log[i].P_rot;
          P(r, c) = (*column)[i];
        }
      }
    }
  }
  for (size_t i = 0; i < log.size(); ++i) {
    const std::string line = path + ":" + std::to_string(table->lineOf(i));  // as readCsv does
    if (i > 0 && log[i].t_ns <= log[i - 1].t_ns) {
      return Error{line + ": column 't_ns': " + std::to_string(log[i].t_ns) +
                   " does not increase (previous row " + std::to_string(log[i - 1].t_ns) + ")"};
    }
    Status s = checkSymmetric(log[i].P_pos, line + ": position block (pos_*)");
    if (s.ok()) s = checkSymmetric(log[i].P_rot, line + ": rotation block (rot_*)");
    if (!s.ok()) return Error{s.error()};
  }
  return log;
}

Status writeCovarianceCsv(const std::string& path, const PoseCovarianceLog& log) {
  auto csv = CsvWriter::open(path, covarianceLogHeader());
  if (!csv) return Error{csv.error()};
  for (const PoseCovarianceSample& s : log) {
    std::vector<CsvCell> row{CsvCell(static_cast<long long>(s.t_ns))};
    for (const Eigen::Matrix3d* P : {&s.P_pos, &s.P_rot}) {
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) row.push_back(CsvCell((*P)(r, c)));
      }
    }
    Status st = csv->writeRow(row);
    if (!st.ok()) return st;
  }
  return csv->close();
}

}  // namespace omnilivo
