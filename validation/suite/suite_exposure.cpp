#include "validation/suite/suite_exposure.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <vector>

namespace omnilivo {
namespace {

struct Pooled {
  double sum_mean = 0.0;
  int runs = 0;  // runs with checked frames
  int checked = 0, within = 0;
};

std::string percent(const char* fmt, double fraction) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), fmt, 100.0 * fraction);
  return buf;
}

}  // namespace

std::string exposureMarkdown(const SuiteResult& result) {
  // (scenario, variant) -> cam_id -> pooled figures
  std::map<std::pair<std::string, std::string>, std::map<int, Pooled>> cells;
  bool any = false;
  for (const SuiteRunResult& r : result.runs) {
    for (const CameraRatioError& e : r.exposure_ratio) {
      Pooled& p = cells[{r.id.scenario, r.id.variant}][e.cam_id];
      p.checked += e.checked;
      p.within += e.within;
      if (e.checked > 0 && std::isfinite(e.mean_abs)) {
        p.sum_mean += e.mean_abs;
        ++p.runs;
        any = true;
      }
    }
  }
  if (!any) return "";
  std::ostringstream md;
  md << "\n## Exposure ratios (tau_c / tau_0 against the simulator's t_0 / t_c)\n\n"
     << "Per camera c >= 1: mean |error| over the checked frames (true ratio steady for 5 "
        "frames, the estimator's std of log(tau_c / tau_0) <= 0.1), mean over seeds; in "
        "parentheses the share of checked frames within 5 %.\n\n";
  md << "| scenario | scene |";
  for (const SuiteVariant& v : result.spec.variants) md << " " << v.name << " |";
  md << "\n|:---|:---|";
  for (size_t i = 0; i < result.spec.variants.size(); ++i) md << "---:|";
  md << "\n";
  for (const SuiteScenario& sc : result.spec.scenarios) {
    md << "| " << sc.motion() << " | " << (sc.scene.empty() ? "–" : sc.scene) << " |";
    for (const SuiteVariant& v : result.spec.variants) {
      auto it = cells.find({sc.name, v.name});
      std::string text;
      if (it != cells.end()) {
        for (const auto& [cam, p] : it->second) {
          if (!text.empty()) text += " · ";
          text += "c" + std::to_string(cam) + " ";
          text += p.runs > 0
                      ? percent("%.2f %%", p.sum_mean / p.runs) + " (" +
                            percent("%.0f %%", static_cast<double>(p.within) / p.checked) + ")"
                      : "–";
        }
      }
      md << " " << (text.empty() ? "–" : text) << " |";
    }
    md << "\n";
  }
  return md.str();
}

nlohmann::json exposureRunJson(const SuiteRunResult& run) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  nlohmann::json a = nlohmann::json::array();
  for (const CameraRatioError& e : run.exposure_ratio) {
    a.push_back({{"cam_id", e.cam_id},
                 {"compared", e.compared},
                 {"checked", e.checked},
                 {"within_5pct", e.within},
                 {"mean_abs_error", num(e.mean_abs)},
                 {"worst_abs_error", num(e.worst)}});
  }
  return a;
}

}  // namespace omnilivo
