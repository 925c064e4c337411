// A small YAML emitter for the manifests `wingman kube` writes: block style, strings quoted where
// YAML could read them as anything else, deterministic (same JSON in, same bytes out).
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace wingman::cli {

/// One YAML document for `object` (its keys in their insertion order).
std::string to_yaml(const nlohmann::ordered_json& object);

}  // namespace wingman::cli
