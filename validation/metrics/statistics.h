#pragma once
// Summary statistics of a list of per-pose errors, as evo reports them (population std, numpy
// median). An empty list gives count 0 and NaN for every statistic (null in JSON).

#include <cstddef>
#include <vector>

namespace omnilivo {

struct ErrorStats {
  size_t count = 0;
  double rmse = 0.0;
  double mean = 0.0;
  double median = 0.0;
  double std = 0.0;  // population standard deviation (ddof = 0), like numpy / evo
  double min = 0.0;
  double max = 0.0;
  double sse = 0.0;  // sum of squared errors
};

ErrorStats computeErrorStats(std::vector<double> values);

}  // namespace omnilivo
