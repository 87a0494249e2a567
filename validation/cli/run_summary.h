#pragma once
// What `omnilivo run` (run_command.cpp) keeps of a run for its closing summary: the estimator
// loop's results and the maps written at the end; and the summary it prints on stdout (skip
// counts of the packets and the bag, the per-frame times, the files written).

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "estimator/core/status.h"
#include "estimator/io/rosbag/bag_reader.h"
#include "estimator/pipeline/estimator_runner.h"
#include "estimator/pipeline/estimator_stats.h"
#include "estimator/vision/map/colored_map.h"

namespace omnilivo::cli {

/// The estimator loop of a run: its summary and what the frame callback gathered.
struct EstimatorRun {
  RunSummary summary;
  double wall_s = 0.0;                        // wall time of the loop
  int64_t frames = 0;                         // frames seen by the callback
  std::map<FrameOutcome, int64_t> warned;     // frames with a warning, per outcome
  std::string write_error;                    // a streamed output failed: the run stopped there
  std::shared_ptr<const ColoredMap> colored;  // vision on: the estimator's latest colored map
};

/// The maps written at the end of a run.
struct RunMapFiles {
  Status pcd, ply;                  // DIR/map.pcd, DIR/map.ply
  bool colored_written = false;     // vision on: DIR/colored_map.pcd/.ply were written too
  Status colored_pcd, colored_ply;  // success when not written
  size_t map_points = 0;
  size_t colored_points = 0;
};

/// Prints the closing summary: frames and the warnings beyond `max_warnings` per kind, packets
/// (Eq. 1-3), bag messages, time per frame, and the outputs in `dir` (ends with '/').
void printRunSummary(const EstimatorRun& run, int max_warnings, const BagReadStats& bag_stats,
                     const std::string& dir, size_t poses_written, const RunMapFiles& maps);

}  // namespace omnilivo::cli
