#pragma once
// The per-frame log (one row per packet: what happened, stage timings, points used, residual
// mean, iterations, posterior position/orientation std, then the vision step's figures, per-camera
// ones as "a;b;c" cells; each camera's posterior photometric error, Eq. 19's e; then the memory
// breakdown, MemoryStats, and the new points refused / points evicted / retired) as named columns
// of plain values, so estimator/io's CsvWriter (or anything else) can write it. The column order is
// fixed.

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "estimator/pipeline/estimator.h"

namespace omnilivo {

using FrameLogValue = std::variant<int64_t, double, std::string>;

/// The column names, in order.
const std::vector<std::string>& frameLogHeader();

/// One row for `frame`, matching frameLogHeader(); the std columns are NaN without a pose.
std::vector<FrameLogValue> frameLogRow(const FrameResult& frame, const StateLayout& layout);

/// The pose covariance log (covariance.csv, one row per frame with a pose): t_ns, then the 3x3
/// position block P(dp_w) and the 3x3 rotation block P(dθ) of the posterior, row-major, in the
/// error-state convention of estimator/core/state.h (dp in the world frame; dθ the right, i.e.
/// body-frame, perturbation R_w_b <- R_w_b Exp(dθ)). Columns: t_ns, pos_xx, pos_xy, ... pos_zz,
/// rot_xx, ... rot_zz.
const std::vector<std::string>& covarianceLogHeader();

/// One covariance.csv row for `frame` (blocks read through layout.pos()/rot()); the matrix cells
/// are NaN when the frame has no pose or its covariance does not fit the layout.
std::vector<FrameLogValue> covarianceLogRow(const FrameResult& frame, const StateLayout& layout);

}  // namespace omnilivo
