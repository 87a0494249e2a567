#pragma once
// The per-frame log (one row per packet: what happened, stage timings, points used, residual
// mean, iterations, posterior position/orientation std, then the vision step's figures, per-camera
// ones as "a;b;c" cells) as named columns of plain values, so
// estimator/io's CsvWriter (or anything else) can write it. The column order is fixed.

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "estimator/estimator.h"

namespace omnilivo {

using FrameLogValue = std::variant<int64_t, double, std::string>;

/// The column names, in order.
const std::vector<std::string>& frameLogHeader();

/// One row for `frame`, matching frameLogHeader(); the std columns are NaN without a pose.
std::vector<FrameLogValue> frameLogRow(const FrameResult& frame, const StateLayout& layout);

}  // namespace omnilivo
