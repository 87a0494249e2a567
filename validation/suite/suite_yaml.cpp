// Suite YAML (validation/suite/suite_spec.h) with errors that name file, key and value.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "estimator/io/yaml_helpers.h"
#include "validation/suite/suite_spec.h"

namespace omnilivo {
namespace {

using yaml_io::YamlErrors;
using yaml_io::YamlMap;

std::string resolve(const std::string& base_dir, const std::string& path) {
  if (path.empty() || std::filesystem::path(path).is_absolute() || base_dir.empty()) return path;
  return (std::filesystem::path(base_dir) / path).lexically_normal().string();
}

std::string emit(const YAML::Node& node) {
  YAML::Emitter out;
  out << node;
  return out.c_str();
}

// The `name:` of a scenario file, read without the simulator (validation must not need it).
Result<std::string> scenarioName(const std::string& path) {
  try {
    const YAML::Node root = YAML::LoadFile(path);
    if (root.IsMap() && root["name"] && root["name"].IsScalar()) {
      return root["name"].as<std::string>();
    }
    return Error{path + ": key 'name': missing (every scenario needs a name)"};
  } catch (const YAML::BadFile&) {
    return Error{path + ": cannot read the scenario file"};
  } catch (const YAML::Exception& e) {
    return Error{path + ": " + e.what()};
  }
}

// The stem of the `scene:` file a scenario names ("../cupola.xml" -> "cupola"), or its `base:`
// scenario's; "" when neither names one.
std::string scenarioScene(const std::string& path, int depth = 0) {
  try {
    const YAML::Node root = YAML::LoadFile(path);
    if (!root.IsMap()) return "";
    if (root["scene"] && root["scene"].IsScalar()) {
      return std::filesystem::path(root["scene"].as<std::string>()).stem().string();
    }
    if (root["base"] && root["base"].IsScalar() && depth < 4) {
      const std::filesystem::path base = root["base"].as<std::string>();
      return scenarioScene(base.is_absolute()
                               ? base.string()
                               : (std::filesystem::path(path).parent_path() / base).string(),
                           depth + 1);
    }
  } catch (const YAML::Exception&) {
  }
  return "";
}

void readSimulate(YamlMap& root, YamlErrors* errors, SuiteSpec* spec) {
  YamlMap sim(root.child("simulate"), "simulate", errors, root.mark("simulate"));
  if (!sim.valid()) return;
  auto add = [&](const char* flag, const std::string& value) {
    spec->simulate_args.push_back(flag);
    spec->simulate_args.push_back(value);
  };
  if (sim.has("max_width")) {
    const int w = sim.readInt("max_width");
    if (w < 16) sim.fail("max_width", "must be >= 16");
    add("--max-width", std::to_string(w));
  }
  if (sim.has("image_scale")) {
    const double s = sim.readDouble("image_scale");
    if (!(s > 0.0 && s <= 1.0)) sim.fail("image_scale", "must be in (0, 1]");
    add("--image-scale", yaml_io::formatDouble(s));
  }
  if (sim.has("lidar_points")) {
    const int n = sim.readInt("lidar_points");
    if (n < 100) sim.fail("lidar_points", "must be >= 100");
    add("--lidar-points", std::to_string(n));
  }
  if (sim.has("duration_s")) {
    const double d = sim.readDouble("duration_s");
    if (!(d > 0.0)) sim.fail("duration_s", "must be > 0");
    add("--duration", yaml_io::formatDouble(d));
  }
  if (sim.has("msaa")) {
    const int n = sim.readInt("msaa");
    if (n < 0 || n > 16) sim.fail("msaa", "must be in [0, 16]");
    add("--msaa", std::to_string(n));
  }
  sim.rejectUnknownKeys();
}

void readVariants(YamlMap& root, YamlErrors* errors, SuiteSpec* spec) {
  const YAML::Node list = root.child("variants");
  if (!list.IsSequence() || list.size() == 0) {
    root.fail("variants", "expected a non-empty list of {name, config}");
    return;
  }
  std::set<std::string> names;
  for (size_t i = 0; i < list.size() && !errors->failed(); ++i) {
    YamlMap v(list[i], "variants[" + std::to_string(i) + "]", errors, root.mark("variants"));
    SuiteVariant variant;
    variant.name = v.readString("name");
    if (v.has("config")) {
      const YAML::Node overlay = v.child("config");
      if (!overlay.IsMap()) {
        v.fail("config", "expected a mapping merged over the base preset");
      } else {
        variant.config_overlay_yaml = emit(overlay);
      }
    }
    v.rejectUnknownKeys();
    if (!names.insert(variant.name).second) v.fail("name", "duplicate variant name");
    spec->variants.push_back(variant);
  }
}

void readScenarios(YamlMap& root, YamlErrors* errors, const std::string& base_dir,
                   SuiteSpec* spec) {
  const YAML::Node list = root.child("scenarios");
  if (!list.IsSequence() || list.size() == 0) {
    root.fail("scenarios", "expected a non-empty list of {scenario, ate_rmse_m, ...}");
    return;
  }
  std::set<std::string> names;
  for (size_t i = 0; i < list.size() && !errors->failed(); ++i) {
    YamlMap s(list[i], "scenarios[" + std::to_string(i) + "]", errors, root.mark("scenarios"));
    SuiteScenario scenario;
    scenario.path = resolve(base_dir, s.readString("scenario"));
    if (s.has("ate_rmse_m")) {
      scenario.thresholds.ate_rmse_m = s.readDouble("ate_rmse_m");
      if (!(scenario.thresholds.ate_rmse_m > 0.0)) s.fail("ate_rmse_m", "must be > 0");
    }
    if (s.has("max_failures")) {
      scenario.thresholds.max_failures = s.readInt("max_failures");
      if (scenario.thresholds.max_failures < 0) s.fail("max_failures", "must be >= 0");
    }
    if (s.has("variants")) {
      const YAML::Node names_node = s.child("variants");
      if (!names_node.IsSequence() || names_node.size() == 0) {
        s.fail("variants", "expected a non-empty list of variant names");
      } else {
        for (const YAML::Node& n : names_node) {
          const std::string name = n.IsScalar() ? n.Scalar() : "";
          if (spec->variant(name) == nullptr) {
            s.fail("variants", "unknown variant (not in the suite's variants)", name);
            break;
          }
          scenario.variants.push_back(name);
        }
      }
    } else {
      for (const SuiteVariant& v : spec->variants) scenario.variants.push_back(v.name);
    }
    if (s.has("ate_rmse_m_by_variant") && !errors->failed()) {
      const YAML::Node node = s.child("ate_rmse_m_by_variant");
      YamlMap by(node, s.path("ate_rmse_m_by_variant"), errors, s.mark("ate_rmse_m_by_variant"));
      if (by.valid()) {
        for (const auto& kv : node) {
          const std::string name = kv.first.IsScalar() ? kv.first.Scalar() : "";
          if (std::find(scenario.variants.begin(), scenario.variants.end(), name) ==
              scenario.variants.end()) {
            by.fail(name, "not a variant run on this scenario");
            break;
          }
          const double bound = by.readDouble(name);
          if (errors->failed()) break;
          if (!(bound > 0.0)) {
            by.fail(name, "must be > 0");
            break;
          }
          scenario.ate_rmse_m_by_variant[name] = bound;
        }
      }
    }
    s.rejectUnknownKeys();
    if (errors->failed()) break;
    auto name = scenarioName(scenario.path);
    if (!name) {
      s.fail("scenario", name.error(), scenario.path);
      break;
    }
    scenario.name = *name;
    scenario.scene = scenarioScene(scenario.path);
    if (!names.insert(scenario.name).second) {
      s.fail("scenario", "scenario '" + scenario.name + "' listed twice");
    }
    spec->scenarios.push_back(scenario);
  }
}

// True when `scenario` runs every variant of the relation's order (its row can be evaluated).
bool runsEveryVariant(const SuiteScenario& scenario, const SuiteRelation& rel) {
  return std::all_of(rel.order.begin(), rel.order.end(), [&](const std::string& v) {
    return std::find(scenario.variants.begin(), scenario.variants.end(), v) !=
           scenario.variants.end();
  });
}

// `gate: true|false`; a gate needs a row of its motion that runs every variant of its order,
// else it could never be evaluated and would pass whatever the figures.
void readGate(YamlMap& m, const SuiteSpec& spec, SuiteRelation* rel) {
  const YAML::Node node = m.child("gate");
  if (!node.IsScalar() || !YAML::convert<bool>::decode(node, rel->gate)) {
    m.fail("gate", "expected true or false");
    return;
  }
  if (rel->gate &&
      std::none_of(spec.scenarios.begin(), spec.scenarios.end(), [&](const SuiteScenario& sc) {
        return (rel->on == "all" || sc.motion() == rel->on) && runsEveryVariant(sc, *rel);
      })) {
    m.fail("gate",
           "no scenario of this motion runs every variant of the order, so the gate "
           "could never be checked");
  }
}

void readRelations(YamlMap& root, YamlErrors* errors, SuiteSpec* spec) {
  const YAML::Node list = root.child("relations");
  if (!list.IsSequence()) {
    root.fail("relations", "expected a list of {on, order, gate}");
    return;
  }
  for (size_t i = 0; i < list.size() && !errors->failed(); ++i) {
    YamlMap m(list[i], "relations[" + std::to_string(i) + "]", errors, root.mark("relations"));
    if (!m.valid()) break;
    SuiteRelation rel;
    rel.on = m.readString("on");
    const YAML::Node order = m.child("order");
    if (!order.IsSequence() || order.size() < 2) {
      m.fail("order", "expected a list of at least two variant names");
    } else {
      for (const YAML::Node& n : order) {
        const std::string name = n.IsScalar() ? n.Scalar() : yaml_io::nodeText(n);
        if (spec->variant(name) == nullptr) {
          m.fail("order", "unknown variant (not in the suite's variants)", name);
          break;
        }
        if (std::find(rel.order.begin(), rel.order.end(), name) != rel.order.end()) {
          m.fail("order", "variant listed twice", name);
          break;
        }
        rel.order.push_back(name);
      }
    }
    if (!errors->failed() && rel.on != "all" &&
        std::none_of(spec->scenarios.begin(), spec->scenarios.end(),
                     [&](const SuiteScenario& sc) { return sc.motion() == rel.on; })) {
      m.fail("on", "no scenario has this motion (use a motion of the tables' first column, or all)",
             rel.on);
    }
    if (!errors->failed() && m.has("gate")) readGate(m, *spec, &rel);
    m.rejectUnknownKeys();
    spec->relations.push_back(rel);
  }
}

}  // namespace

std::string SuiteRelation::label() const {
  std::string s;
  for (size_t i = 0; i < order.size(); ++i) s += (i > 0 ? " <= " : "") + order[i];
  return s + " on " + on;
}

const SuiteVariant* SuiteSpec::variant(const std::string& variant_name) const {
  for (const SuiteVariant& v : variants) {
    if (v.name == variant_name) return &v;
  }
  return nullptr;
}

Result<SuiteSpec> parseSuiteYaml(const std::string& yaml_text, const std::string& source,
                                 const std::string& base_dir) {
  YAML::Node doc;
  try {
    doc = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    return Error{source + ": " + e.what()};
  }
  YamlErrors errors(source);
  YamlMap root(doc, "", &errors);
  SuiteSpec spec;
  spec.source = source;
  if (root.valid()) {
    spec.name = root.readString("name");
    spec.size = root.stringOr("size", "ci");
    if (spec.size != "ci" && spec.size != "full") root.fail("size", "must be ci or full");
    if (root.has("seeds")) {
      const YAML::Node seeds = root.child("seeds");
      spec.seeds.clear();
      if (!seeds.IsSequence() || seeds.size() == 0) {
        root.fail("seeds", "expected a non-empty list of non-negative integers");
      } else {
        for (const YAML::Node& n : seeds) {
          long long v = 0;
          if (!n.IsScalar() || !yaml_io::parseInt(n.Scalar(), &v) || v < 0) {
            root.fail("seeds", "expected non-negative integers", yaml_io::nodeText(n));
            break;
          }
          spec.seeds.push_back(static_cast<uint64_t>(v));
        }
      }
    }
    if (root.has("config")) spec.base_config = resolve(base_dir, root.readString("config"));
    if (root.has("nees")) {
      const YAML::Node n = root.child("nees");
      bool value = false;
      if (!n.IsScalar() || !YAML::convert<bool>::decode(n, value)) {
        root.fail("nees", "expected true or false");
      }
      spec.nees = value;
    }
    if (root.has("simulate")) readSimulate(root, &errors, &spec);
    if (!errors.failed()) readVariants(root, &errors, &spec);
    if (!errors.failed()) readScenarios(root, &errors, base_dir, &spec);
    if (!errors.failed() && root.has("relations")) readRelations(root, &errors, &spec);
    if (!errors.failed()) root.rejectUnknownKeys();
  }
  if (errors.failed()) return Error{errors.message()};
  return spec;
}

Result<SuiteSpec> loadSuiteYaml(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error{path + ": cannot read the suite file"};
  std::stringstream text;
  text << in.rdbuf();
  const std::string base_dir = std::filesystem::path(path).parent_path().string();
  return parseSuiteYaml(text.str(), path, base_dir);
}

namespace {

// Overlay merged into base: maps key by key (recursively), anything else replaced.
YAML::Node merge(const YAML::Node& base, const YAML::Node& overlay) {
  if (!base.IsMap() || !overlay.IsMap()) return YAML::Clone(overlay);
  YAML::Node out = YAML::Clone(base);
  for (const auto& kv : overlay) {
    const std::string key = kv.first.as<std::string>();
    out[key] = base[key] ? merge(base[key], kv.second) : YAML::Clone(kv.second);
  }
  return out;
}

}  // namespace

Result<std::string> mergeVariantConfig(const std::string& base_config_path,
                                       const std::string& overlay_yaml) {
  YAML::Node base(YAML::NodeType::Map);
  try {
    if (!base_config_path.empty()) base = YAML::LoadFile(base_config_path);
  } catch (const YAML::BadFile&) {
    return Error{base_config_path + ": cannot read the estimator preset"};
  } catch (const YAML::Exception& e) {
    return Error{base_config_path + ": " + e.what()};
  }
  if (base.IsNull()) base = YAML::Node(YAML::NodeType::Map);
  if (!overlay_yaml.empty()) {
    try {
      base = merge(base, YAML::Load(overlay_yaml));
    } catch (const YAML::Exception& e) {
      return Error{std::string("variant config overlay: ") + e.what()};
    }
  }
  return emit(base);
}

}  // namespace omnilivo
