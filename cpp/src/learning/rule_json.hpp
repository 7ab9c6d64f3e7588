#pragma once
// Keeping rules to and from JSON (private to the library: checkpoints and scenario files).
#include <nlohmann/json.hpp>

#include "rapidadapt/learning/keeping_rule.hpp"

namespace rapidadapt {

nlohmann::json rule_to_json(const KeepingRule& rule);
// Missing fields take the rule's defaults; unknown fields and bad values throw std::invalid_argument.
KeepingRule rule_from_json(const nlohmann::json& j);
// Throws std::invalid_argument naming the first key of `j` not in `allowed`.
void check_keys(const nlohmann::json& j, std::initializer_list<const char*> allowed, const std::string& where);

}  // namespace rapidadapt
