#include "validation/metrics/metrics_json.h"

#include <cmath>

namespace omnilivo {
namespace {

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

}  // namespace

void to_json(nlohmann::json& j, const ErrorStats& s) {
  j = nlohmann::json{{"count", s.count},       {"rmse", number(s.rmse)},
                     {"mean", number(s.mean)}, {"median", number(s.median)},
                     {"std", number(s.std)},   {"min", number(s.min)},
                     {"max", number(s.max)},   {"sse", number(s.sse)}};
}

void to_json(nlohmann::json& j, const SimilarityTransform& s) {
  nlohmann::json R = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) {
    R.push_back({s.R(r, 0), s.R(r, 1), s.R(r, 2)});
  }
  j = nlohmann::json{
      {"scale", s.scale}, {"rotation", R}, {"translation", {s.t.x(), s.t.y(), s.t.z()}}};
}

void to_json(nlohmann::json& j, const AteResult& r) {
  j = nlohmann::json{{"translation_m", r.translation_m}, {"rotation_deg", r.rotation_deg}};
}

void to_json(nlohmann::json& j, const RpeResult& r) {
  j = nlohmann::json{{"delta", r.options.delta},         {"unit", rpeUnitName(r.options.unit)},
                     {"all_pairs", r.options.all_pairs}, {"segments", r.segments.size()},
                     {"translation_m", r.translation_m}, {"rotation_deg", r.rotation_deg}};
}

void to_json(nlohmann::json& j, const EvaluationResult& r) {
  j = nlohmann::json{
      {"association",
       {{"max_dt_s", static_cast<double>(r.options.association.max_dt_ns) * 1e-9},
        {"offset_s", static_cast<double>(r.options.association.offset_ns) * 1e-9},
        {"gt_poses", r.gt_poses},
        {"est_poses", r.est_poses},
        {"matched_pairs", r.pairs.size()}}},
      {"gt_duration_s", r.gt_duration_s},
      {"gt_path_length_m", r.gt_path_length_m},
      {"alignment", {{"mode", alignmentModeName(r.options.alignment)}, {"S_gt_est", r.S_gt_est}}},
      {"ate", r.ate},
      {"rpe", r.rpe}};
}

}  // namespace omnilivo
