#include "estimator/core/esikf_measurement.h"

#include <algorithm>
#include <sstream>

namespace omnilivo {

LinearizedMeasurement::LinearizedMeasurement(std::vector<StateBlock> blocks_in)
    : blocks(std::move(blocks_in)) {
  int n = 0;
  for (const StateBlock& b : blocks) n += b.size;
  HtWH = Eigen::MatrixXd::Zero(n, n);
  HtWr = Eigen::VectorXd::Zero(n);
}

int LinearizedMeasurement::addRows(const Eigen::MatrixXd& H, const Eigen::VectorXd& r,
                                   const Eigen::VectorXd& var) {
  if (H.rows() != r.size() || var.size() != r.size()) return 0;
  int added = 0;
  for (Eigen::Index i = 0; i < H.rows(); ++i) added += addRow(H.row(i), r(i), var(i)) ? 1 : 0;
  return added;
}

std::string LinearizedMeasurement::checkAgainst(const StateLayout& layout) const {
  std::ostringstream os;
  int n = 0;
  std::vector<std::pair<int, int>> spans;
  for (const StateBlock& b : blocks) {
    if (b.size <= 0 || b.offset < 0 || b.offset + b.size > layout.dim()) {
      os << "measurement block [" << b.offset << ", " << b.offset + b.size
         << ") lies outside the error state of dimension " << layout.dim();
      return os.str();
    }
    spans.emplace_back(b.offset, b.offset + b.size);
    n += b.size;
  }
  std::sort(spans.begin(), spans.end());
  for (size_t i = 1; i < spans.size(); ++i) {
    if (spans[i].first < spans[i - 1].second) {
      os << "measurement blocks overlap at error-state index " << spans[i].first << " ("
         << layout.nameOf(spans[i].first) << ")";
      return os.str();
    }
  }
  if (HtWH.rows() != n || HtWH.cols() != n || HtWr.size() != n) {
    os << "measurement normal equations are " << HtWH.rows() << "x" << HtWH.cols() << " / "
       << HtWr.size() << " but its blocks span " << n << " columns";
    return os.str();
  }
  if (!HtWH.allFinite() || !HtWr.allFinite() || !std::isfinite(chi2) || !std::isfinite(sum_sq)) {
    return "measurement normal equations hold NaN or inf";
  }
  return "";
}

}  // namespace omnilivo
