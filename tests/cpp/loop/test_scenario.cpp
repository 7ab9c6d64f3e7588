// The scenario vocabulary (loop/scenario.hpp, design.md §7 "One vocabulary"): one canonical name per
// built-in scenario, '-' for '_' and the old names accepted, the closest name for a misspelt one.
#include <doctest/doctest.h>

#include <algorithm>
#include <stdexcept>
#include <string>

#include "rapidadapt/common/suggest.hpp"
#include "rapidadapt/loop/scenario.hpp"

using namespace rapidadapt;

namespace {
std::string hyphenated(std::string s) {
  std::replace(s.begin(), s.end(), '_', '-');
  return s;
}
std::string message_of(const std::string& name) {
  try {
    find_scenario(name);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("every built-in scenario is found by its name and by its '-' spelling, to the same spec") {
  for (const std::string& name : builtin_scenario_names()) {
    CHECK(name.find('-') == std::string::npos);
    CHECK(canonical_scenario_name(name) == name);
    CHECK(canonical_scenario_name(hyphenated(name)) == name);
    CHECK(find_scenario(hyphenated(name)).to_json() == find_scenario(name).to_json());
    CHECK(find_scenario(hyphenated(name)).name == name);
  }
}

TEST_CASE("old names are aliases: accepted, resolved to the canonical scenario, never listed") {
  REQUIRE_FALSE(scenario_aliases().empty());
  const auto& names = builtin_scenario_names();
  for (const auto& [alias, canonical] : scenario_aliases()) {
    CHECK(std::find(names.begin(), names.end(), alias) == names.end());
    CHECK(std::find(names.begin(), names.end(), canonical) != names.end());
    CHECK(canonical_scenario_name(alias) == canonical);
    CHECK(canonical_scenario_name(hyphenated(alias)) == canonical);
    CHECK(find_scenario(hyphenated(alias)).to_json() == find_scenario(canonical).to_json());
  }
  CHECK(canonical_scenario_name("preference-junction") == "preference_tjunction");
}

TEST_CASE("a name that is none of them: no canonical name; find_scenario suggests the closest canonical one") {
  CHECK(canonical_scenario_name("policy_statc").empty());
  CHECK(canonical_scenario_name("static_obstacle").empty());  // an arena, not a scenario
  CHECK(closest_scenario_name("policy_statc") == "policy_static");
  CHECK(closest_scenario_name("policy-dynamc") == "policy_dynamic");
  CHECK(closest_scenario_name("preference-juncton") == "preference_tjunction");  // via the alias
  CHECK(closest_scenario_name("xyz").empty());
  CHECK(message_of("policy-statc").find("(did you mean 'policy_static'?)") != std::string::npos);
  CHECK(message_of("preference_juncton").find("(did you mean 'preference_tjunction'?)") != std::string::npos);
  CHECK(message_of("qqqqqqqq").find("did you mean") == std::string::npos);
}

TEST_CASE("closest_name: edit distance with transpositions, case-insensitive, within a limit") {
  const std::vector<std::string> names{"reproduce", "run", "sweep"};
  CHECK(closest_name("reprodcue", names) == "reproduce");  // one transposition
  CHECK(closest_name("RUN", names) == "run");
  CHECK(closest_name("swep", names) == "sweep");
  CHECK(closest_name("animate", names).empty());
  CHECK(did_you_mean("rn", names) == " (did you mean 'run'?)");
  CHECK(did_you_mean("zzzzzzzzz", names).empty());
}
