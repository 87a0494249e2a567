#include "validation/cli/run_summary.h"

#include <cstdio>

#include "estimator/core/process_memory.h"
#include "estimator/packets/packet_builder.h"

namespace omnilivo::cli {
namespace {

// Every non-zero count of the packet builder's report, one line each.
void printPacketReport(const PacketReport& r) {
  auto line = [](const char* label, int64_t v) {
    if (v != 0) std::printf("  %-28s %lld\n", label, static_cast<long long>(v));
  };
  std::printf("packets (Eq. 1-3)\n");
  line("packets", r.packets);
  line("points in", r.points_in);
  line("points assigned", r.points_assigned);
  for (int i = 0; i < kNumPointDropReasons; ++i) {
    const std::string label =
        std::string("points dropped: ") + toString(static_cast<PointDropReason>(i));
    line(label.c_str(), r.points_dropped[static_cast<size_t>(i)]);
  }
  line("scans backwards (skipped)", r.scans_backwards);
  line("scans late (skipped)", r.scans_late_arrival);
  line("imu backwards (skipped)", r.imu_backwards);
  line("imu non-finite (skipped)", r.imu_non_finite);
  line("imu late (skipped)", r.imu_late_arrival);
  line("imu gaps", static_cast<int64_t>(r.imu_gaps.size()));
  line("packets with imu incomplete", r.packets_imu_incomplete);
  line("images ignored", r.images_ignored);
  line("images unmatched (skipped)", static_cast<int64_t>(r.unmatched_images.size()));
  line("images backwards (skipped)", [&] {
    int64_t n = 0;
    for (int64_t v : r.images_backwards_per_camera) n += v;
    return n;
  }());
  for (size_t c = 0; c < r.missing_images_per_camera.size(); ++c) {
    const std::string label = "packets missing camera " + std::to_string(c);
    line(label.c_str(), r.missing_images_per_camera[c]);
  }
  line("triggers non-monotonic", r.triggers_non_monotonic);
}

void printFrameReport(const EstimatorRun& run, int max_warnings) {
  std::printf("\nsummary (%.1f s wall, %lld measurements)\n", run.wall_s,
              static_cast<long long>(run.summary.measurements));
  std::printf("frames\n%s", formatReport(run.summary.estimator).c_str());
  for (const auto& [outcome, n] : run.warned) {
    if (n > max_warnings) {
      std::printf("  (%lld more '%s' warnings not shown)\n",
                  static_cast<long long>(n - max_warnings), toString(outcome));
    }
  }
}

void printBagReport(const BagReadStats& bag_stats) {
  std::printf("bag\n  %-28s %llu\n", "messages decoded",
              static_cast<unsigned long long>(bag_stats.decoded()));
  if (bag_stats.skipped_malformed()) {
    std::printf("  %-28s %llu\n", "messages malformed (skipped)",
                static_cast<unsigned long long>(bag_stats.skipped_malformed()));
  }
}

void printFrameTimes(const RunSummary& summary) {
  std::printf("time per frame (frames with a pose)\n");
  std::printf("  %-28s mean %.2f ms  p95 %.2f ms  (n=%zu)\n", "whole frame",
              RunSummary::mean(summary.frame_ms), RunSummary::percentile(summary.frame_ms, 0.95),
              summary.frame_ms.size());
  std::printf("  %-28s mean %.2f ms  p95 %.2f ms\n", "LiDAR update",
              RunSummary::mean(summary.update_ms), RunSummary::percentile(summary.update_ms, 0.95));
}

// Where the memory is after the last frame (frames.csv has it per frame), and the process's peak.
void printMemory(const RunSummary& summary) {
  const MemoryStats& m = summary.last_memory;
  auto mb = [](int64_t bytes) { return static_cast<double>(bytes) / (1024.0 * 1024.0); };
  std::printf("memory (after the last frame)\n");
  const int64_t peak = peakResidentSetBytes();
  if (peak >= 0) std::printf("  %-28s %.1f MB\n", "peak resident (process)", mb(peak));
  if (m.rss_bytes >= 0) std::printf("  %-28s %.1f MB\n", "resident now", mb(m.rss_bytes));
  std::printf("  %-28s %.1f MB\n", "voxel map", mb(m.voxel_map_bytes));
  std::printf("  %-28s %.1f MB (%lld observations)\n", "visual points and patches",
              mb(m.visual_map_bytes), static_cast<long long>(m.visual_observations));
  std::printf("  %-28s %.1f MB\n", "colored map", mb(m.colored_map_bytes));
  std::printf("  %-28s %.1f MB\n", "image pyramids kept", mb(m.image_pool_bytes));
  std::printf("  %-28s %.1f MB (%lld points)\n", "exported LiDAR map", mb(m.map_cloud_bytes),
              static_cast<long long>(m.map_cloud_points));
}

// The files written; a map whose writing failed is left out (the error follows on stderr).
void printOutputs(const std::string& dir, size_t poses_written, const RunMapFiles& maps) {
  std::printf("outputs\n  %strajectory.tum (%zu poses)\n  %sframes.csv\n  %scovariance.csv\n",
              dir.c_str(), poses_written, dir.c_str(), dir.c_str());
  if (maps.pcd.ok()) std::printf("  %smap.pcd (%zu points)\n", dir.c_str(), maps.map_points);
  if (maps.ply.ok()) std::printf("  %smap.ply\n", dir.c_str());
  if (maps.colored_written && maps.colored_pcd.ok()) {
    std::printf("  %scolored_map.pcd/.ply (%zu colored points)\n", dir.c_str(),
                maps.colored_points);
  }
}

}  // namespace

void printRunSummary(const EstimatorRun& run, int max_warnings, const BagReadStats& bag_stats,
                     const std::string& dir, size_t poses_written, const RunMapFiles& maps) {
  printFrameReport(run, max_warnings);
  printPacketReport(run.summary.packets);
  printBagReport(bag_stats);
  printFrameTimes(run.summary);
  printMemory(run.summary);
  printOutputs(dir, poses_written, maps);
}

}  // namespace omnilivo::cli
