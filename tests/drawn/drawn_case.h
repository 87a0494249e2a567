#pragma once
// A drawn scenario: the spec RapidCheck drew (drawn_spec.h), the Scenario it makes over one of
// the bundled scenario files, and the run options. The case keeps the YAML text it printed and
// runs the Scenario parsed from that text, which is what `omnilivo simulate` reads from the file,
// so the printed file reproduces the case bit for bit. (Printing the parsed Scenario again would
// not do: a mount's rotation passes through a quaternion, and writing and reading it again can
// move its last bit.)
//
// Printing (RapidCheck's showValue, found by argument-dependent lookup): a one-line summary of
// the draw, the scenario YAML, the path of a copy of it under the test's temporary directory, and
// the `omnilivo simulate` / `omnilivo run` command lines that rerun the case.

#include <ostream>
#include <string>

#include "sim/scenario/scenario.h"
#include "tests/drawn/drawn_run_options.h"
#include "tests/drawn/drawn_spec.h"

namespace omnilivo::drawn {

struct DrawnCase {
  DrawnSpec spec;
  std::string yaml;   // scenarioToYaml of the drawn scenario
  Scenario scenario;  // parseScenarioYaml(yaml)
  DrawnRunOptions run;
};

/// The scenario and run options of a spec (throws std::runtime_error when a bundled scenario
/// file or scene cannot be read: a broken checkout, not a property failure).
DrawnCase makeDrawnCase(const DrawnSpec& spec, const DrawnParams& params);

/// One line: base, cameras, spacing, FoV, image, exposures, motion, lighting, noise, duration.
std::string describe(const DrawnCase& c);

/// The commands that rerun the case from its YAML at yaml_path into out_dir.
std::string reproduceCommands(const DrawnCase& c, const std::string& yaml_path,
                              const std::string& out_dir);

/// Writes the case's YAML under testing::TempDir() (named by the running test and a hash of the
/// YAML) and returns its path; empty when it could not be written.
std::string writeCaseYaml(const DrawnCase& c);

void showValue(const DrawnCase& c, std::ostream& os);

}  // namespace omnilivo::drawn
