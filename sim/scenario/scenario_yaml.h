#pragma once
// Scenario <-> YAML. The format is documented by the files in scenes/scenarios/ (turning.yaml
// shows every key). Errors name the file, the key path (e.g. `rig.cameras[1].width`) and the
// offending value; unknown keys are errors (typos do not pass silently). Never throws.

#include <optional>
#include <string>

#include "estimator/core/status.h"
#include "sim/scenario/scenario.h"

namespace omnilivo {

/// Loads a scenario file. `size` overrides the file's `size:` key (default ci). A relative
/// `scene:` path is resolved against the YAML file's directory.
Result<Scenario> loadScenarioYaml(const std::string& path,
                                  std::optional<ScenarioSize> size = std::nullopt);

/// Parses YAML text; `source` names it in errors, `base_dir` resolves a relative scene path.
Result<Scenario> parseScenarioYaml(const std::string& yaml_text, const std::string& source,
                                   const std::string& base_dir = "");

/// Writes a scenario so that parseScenarioYaml reads it back (cameras and mounts explicitly).
std::string scenarioToYaml(const Scenario& scenario);

}  // namespace omnilivo
