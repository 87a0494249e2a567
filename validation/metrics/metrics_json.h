#pragma once
// JSON form of the evaluation results (nlohmann_json, found by ADL: `nlohmann::json j = result;`).
// Statistics of an empty set (NaN) are written as null. Per-pose error series are not written.

#include <nlohmann/json.hpp>

#include "validation/metrics/evaluate.h"

namespace omnilivo {

// NOLINTBEGIN(readability-identifier-naming): nlohmann_json requires these names.
void to_json(nlohmann::json& j, const ErrorStats& s);
void to_json(nlohmann::json& j, const SimilarityTransform& s);
void to_json(nlohmann::json& j, const AteResult& r);
void to_json(nlohmann::json& j, const RpeResult& r);
void to_json(nlohmann::json& j, const EvaluationResult& r);
// NOLINTEND(readability-identifier-naming)

}  // namespace omnilivo
