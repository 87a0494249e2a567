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

std::string Resolve(const std::string& base_dir, const std::string& path) {
  if (path.empty() || std::filesystem::path(path).is_absolute() || base_dir.empty()) return path;
  return (std::filesystem::path(base_dir) / path).lexically_normal().string();
}

std::string Emit(const YAML::Node& node) {
  YAML::Emitter out;
  out << node;
  return out.c_str();
}

// The `name:` of a scenario file, read without the simulator (validation must not need it).
Result<std::string> ScenarioName(const std::string& path) {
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
std::string ScenarioScene(const std::string& path, int depth = 0) {
  try {
    const YAML::Node root = YAML::LoadFile(path);
    if (!root.IsMap()) return "";
    if (root["scene"] && root["scene"].IsScalar()) {
      return std::filesystem::path(root["scene"].as<std::string>()).stem().string();
    }
    if (root["base"] && root["base"].IsScalar() && depth < 4) {
      const std::filesystem::path base = root["base"].as<std::string>();
      return ScenarioScene(base.is_absolute()
                               ? base.string()
                               : (std::filesystem::path(path).parent_path() / base).string(),
                           depth + 1);
    }
  } catch (const YAML::Exception&) {
  }
  return "";
}

void ReadSimulate(YamlMap& root, YamlErrors* errors, SuiteSpec* spec) {
  YamlMap sim(root.Child("simulate"), "simulate", errors, root.Mark("simulate"));
  if (!sim.valid()) return;
  auto add = [&](const char* flag, const std::string& value) {
    spec->simulate_args.push_back(flag);
    spec->simulate_args.push_back(value);
  };
  if (sim.Has("max_width")) {
    const int w = sim.Int("max_width");
    if (w < 16) sim.Fail("max_width", "must be >= 16");
    add("--max-width", std::to_string(w));
  }
  if (sim.Has("image_scale")) {
    const double s = sim.Double("image_scale");
    if (!(s > 0.0 && s <= 1.0)) sim.Fail("image_scale", "must be in (0, 1]");
    add("--image-scale", yaml_io::FormatDouble(s));
  }
  if (sim.Has("lidar_points")) {
    const int n = sim.Int("lidar_points");
    if (n < 100) sim.Fail("lidar_points", "must be >= 100");
    add("--lidar-points", std::to_string(n));
  }
  if (sim.Has("duration_s")) {
    const double d = sim.Double("duration_s");
    if (!(d > 0.0)) sim.Fail("duration_s", "must be > 0");
    add("--duration", yaml_io::FormatDouble(d));
  }
  if (sim.Has("msaa")) {
    const int n = sim.Int("msaa");
    if (n < 0 || n > 16) sim.Fail("msaa", "must be in [0, 16]");
    add("--msaa", std::to_string(n));
  }
  sim.RejectUnknownKeys();
}

void ReadVariants(YamlMap& root, YamlErrors* errors, SuiteSpec* spec) {
  const YAML::Node list = root.Child("variants");
  if (!list.IsSequence() || list.size() == 0) {
    root.Fail("variants", "expected a non-empty list of {name, config}");
    return;
  }
  std::set<std::string> names;
  for (size_t i = 0; i < list.size() && !errors->failed(); ++i) {
    YamlMap v(list[i], "variants[" + std::to_string(i) + "]", errors, root.Mark("variants"));
    SuiteVariant variant;
    variant.name = v.String("name");
    if (v.Has("config")) {
      const YAML::Node overlay = v.Child("config");
      if (!overlay.IsMap()) {
        v.Fail("config", "expected a mapping merged over the base preset");
      } else {
        variant.config_overlay_yaml = Emit(overlay);
      }
    }
    v.RejectUnknownKeys();
    if (!names.insert(variant.name).second) v.Fail("name", "duplicate variant name");
    spec->variants.push_back(variant);
  }
}

void ReadScenarios(YamlMap& root, YamlErrors* errors, const std::string& base_dir,
                   SuiteSpec* spec) {
  const YAML::Node list = root.Child("scenarios");
  if (!list.IsSequence() || list.size() == 0) {
    root.Fail("scenarios", "expected a non-empty list of {scenario, ate_rmse_m, ...}");
    return;
  }
  std::set<std::string> names;
  for (size_t i = 0; i < list.size() && !errors->failed(); ++i) {
    YamlMap s(list[i], "scenarios[" + std::to_string(i) + "]", errors, root.Mark("scenarios"));
    SuiteScenario scenario;
    scenario.path = Resolve(base_dir, s.String("scenario"));
    if (s.Has("ate_rmse_m")) {
      scenario.thresholds.ate_rmse_m = s.Double("ate_rmse_m");
      if (!(scenario.thresholds.ate_rmse_m > 0.0)) s.Fail("ate_rmse_m", "must be > 0");
    }
    if (s.Has("max_failures")) {
      scenario.thresholds.max_failures = s.Int("max_failures");
      if (scenario.thresholds.max_failures < 0) s.Fail("max_failures", "must be >= 0");
    }
    if (s.Has("variants")) {
      const YAML::Node names_node = s.Child("variants");
      if (!names_node.IsSequence() || names_node.size() == 0) {
        s.Fail("variants", "expected a non-empty list of variant names");
      } else {
        for (const YAML::Node& n : names_node) {
          const std::string name = n.IsScalar() ? n.Scalar() : "";
          if (spec->variant(name) == nullptr) {
            s.Fail("variants", "unknown variant (not in the suite's variants)", name);
            break;
          }
          scenario.variants.push_back(name);
        }
      }
    } else {
      for (const SuiteVariant& v : spec->variants) scenario.variants.push_back(v.name);
    }
    if (s.Has("ate_rmse_m_by_variant") && !errors->failed()) {
      const YAML::Node node = s.Child("ate_rmse_m_by_variant");
      YamlMap by(node, s.Path("ate_rmse_m_by_variant"), errors, s.Mark("ate_rmse_m_by_variant"));
      if (by.valid()) {
        for (const auto& kv : node) {
          const std::string name = kv.first.IsScalar() ? kv.first.Scalar() : "";
          if (std::find(scenario.variants.begin(), scenario.variants.end(), name) ==
              scenario.variants.end()) {
            by.Fail(name, "not a variant run on this scenario");
            break;
          }
          const double bound = by.Double(name);
          if (errors->failed()) break;
          if (!(bound > 0.0)) {
            by.Fail(name, "must be > 0");
            break;
          }
          scenario.ate_rmse_m_by_variant[name] = bound;
        }
      }
    }
    s.RejectUnknownKeys();
    if (errors->failed()) break;
    auto name = ScenarioName(scenario.path);
    if (!name) {
      s.Fail("scenario", name.error(), scenario.path);
      break;
    }
    scenario.name = *name;
    scenario.scene = ScenarioScene(scenario.path);
    if (!names.insert(scenario.name).second) {
      s.Fail("scenario", "scenario '" + scenario.name + "' listed twice");
    }
    spec->scenarios.push_back(scenario);
  }
}

void ReadRelations(YamlMap& root, YamlErrors* errors, SuiteSpec* spec) {
  const YAML::Node list = root.Child("relations");
  if (!list.IsSequence()) {
    root.Fail("relations", "expected a list of {on, order}");
    return;
  }
  for (size_t i = 0; i < list.size() && !errors->failed(); ++i) {
    YamlMap m(list[i], "relations[" + std::to_string(i) + "]", errors, root.Mark("relations"));
    if (!m.valid()) break;
    SuiteRelation rel;
    rel.on = m.String("on");
    const YAML::Node order = m.Child("order");
    if (!order.IsSequence() || order.size() < 2) {
      m.Fail("order", "expected a list of at least two variant names");
    } else {
      for (const YAML::Node& n : order) {
        const std::string name = n.IsScalar() ? n.Scalar() : yaml_io::NodeText(n);
        if (spec->variant(name) == nullptr) {
          m.Fail("order", "unknown variant (not in the suite's variants)", name);
          break;
        }
        if (std::find(rel.order.begin(), rel.order.end(), name) != rel.order.end()) {
          m.Fail("order", "variant listed twice", name);
          break;
        }
        rel.order.push_back(name);
      }
    }
    if (!errors->failed() && rel.on != "all" &&
        std::none_of(spec->scenarios.begin(), spec->scenarios.end(),
                     [&](const SuiteScenario& sc) { return sc.motion() == rel.on; })) {
      m.Fail("on", "no scenario has this motion (use a motion of the tables' first column, or all)",
             rel.on);
    }
    m.RejectUnknownKeys();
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

Result<SuiteSpec> ParseSuiteYaml(const std::string& yaml_text, const std::string& source,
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
    spec.name = root.String("name");
    spec.size = root.StringOr("size", "ci");
    if (spec.size != "ci" && spec.size != "full") root.Fail("size", "must be ci or full");
    if (root.Has("seeds")) {
      const YAML::Node seeds = root.Child("seeds");
      spec.seeds.clear();
      if (!seeds.IsSequence() || seeds.size() == 0) {
        root.Fail("seeds", "expected a non-empty list of non-negative integers");
      } else {
        for (const YAML::Node& n : seeds) {
          long long v = 0;
          if (!n.IsScalar() || !yaml_io::ParseInt(n.Scalar(), &v) || v < 0) {
            root.Fail("seeds", "expected non-negative integers", yaml_io::NodeText(n));
            break;
          }
          spec.seeds.push_back(static_cast<uint64_t>(v));
        }
      }
    }
    if (root.Has("config")) spec.base_config = Resolve(base_dir, root.String("config"));
    if (root.Has("nees")) {
      const YAML::Node n = root.Child("nees");
      bool value = false;
      if (!n.IsScalar() || !YAML::convert<bool>::decode(n, value)) {
        root.Fail("nees", "expected true or false");
      }
      spec.nees = value;
    }
    if (root.Has("simulate")) ReadSimulate(root, &errors, &spec);
    if (!errors.failed()) ReadVariants(root, &errors, &spec);
    if (!errors.failed()) ReadScenarios(root, &errors, base_dir, &spec);
    if (!errors.failed() && root.Has("relations")) ReadRelations(root, &errors, &spec);
    if (!errors.failed()) root.RejectUnknownKeys();
  }
  if (errors.failed()) return Error{errors.message()};
  return spec;
}

Result<SuiteSpec> LoadSuiteYaml(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error{path + ": cannot read the suite file"};
  std::stringstream text;
  text << in.rdbuf();
  const std::string base_dir = std::filesystem::path(path).parent_path().string();
  return ParseSuiteYaml(text.str(), path, base_dir);
}

namespace {

// Overlay merged into base: maps key by key (recursively), anything else replaced.
YAML::Node Merge(const YAML::Node& base, const YAML::Node& overlay) {
  if (!base.IsMap() || !overlay.IsMap()) return YAML::Clone(overlay);
  YAML::Node out = YAML::Clone(base);
  for (const auto& kv : overlay) {
    const std::string key = kv.first.as<std::string>();
    out[key] = base[key] ? Merge(base[key], kv.second) : YAML::Clone(kv.second);
  }
  return out;
}

}  // namespace

Result<std::string> MergeVariantConfig(const std::string& base_config_path,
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
      base = Merge(base, YAML::Load(overlay_yaml));
    } catch (const YAML::Exception& e) {
      return Error{std::string("variant config overlay: ") + e.what()};
    }
  }
  return Emit(base);
}

}  // namespace omnilivo
