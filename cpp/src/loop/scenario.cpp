#include "rapidadapt/loop/scenario.hpp"

#include "rapidadapt/common/input_files.hpp"
#include "rapidadapt/common/suggest.hpp"

#include "rapidadapt/learning/policy_learner.hpp"
#include "rapidadapt/learning/preference_learner.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "rapidadapt/loop/asking_teacher.hpp"
#include "rapidadapt/common/rng.hpp"
#include "rapidadapt/world/arena.hpp"
#include "learning/rule_json.hpp"

namespace rapidadapt {
namespace {

using nlohmann::json;

// The built-in scenarios of the thesis' experiments. policy_static / policy_dynamic are the policy
// experiments of design.md §5.3/§6.3 (levels policies, state learner, 60 s of autonomy after the
// teaching); policy_*_thesis are the thesis' setting as first built (near/far policies, the
// per-proposition PolicyLearner), kept for the comparison. Simulated robots may run faster than the
// PeopleBot (design.md §5); the virtual ones use 0.3 m/s and 45 deg/s so a trial takes tens of
// seconds; preference_peoplebot is the real robot's 3.6.2 setting (5 Hz, 90 mm/s, 15 deg/s).
const std::map<std::string, const char*>& builtin_texts() {
  static const std::map<std::string, const char*> texts = {
      {"policy_static_thesis", R"({"name": "policy_static_thesis", "arena": "static_obstacle", "duration_s": 120,
          "robot": {"speed": 0.3, "turn_rate_deg": 45},
          "teacher": {"kind": "policy", "schedule": [[0, "avoid"], [1200, "approach"]]},
          "learner": {"kind": "policy"}})"},
      {"policy_dynamic_thesis", R"({"name": "policy_dynamic_thesis", "arena": "dynamic_obstacles", "duration_s": 180,
          "robot": {"speed": 0.3, "turn_rate_deg": 45},
          "teacher": {"kind": "policy", "schedule": [[0, "avoid"], [1200, "approach"], [2400, "avoid"]]},
          "learner": {"kind": "policy"}})"},
      {"policy_static", R"({"name": "policy_static", "arena": "static_obstacle_6m", "duration_s": 180,
          "robot": {"speed": 0.3, "turn_rate_deg": 45, "turn_speed": 0.15}, "sensors": {"thresholds": [1.0, 2.5]},
          "start": "random", "start_clearance": 1.0,
          "teacher": {"kind": "policy", "policies": "levels", "schedule": [[0, "avoid"], [1200, "approach"]], "duty": [180, 120]},
          "learner": {"kind": "state", "change_states": 1, "generalizer": "tree", "mirror": [0, 2, 1],
                      "mapped_expert": false, "recall_by_generalizer": true}})"},
      {"policy_dynamic", R"({"name": "policy_dynamic", "arena": "dynamic_obstacles", "duration_s": 240,
          "robot": {"speed": 0.3, "turn_rate_deg": 45, "turn_speed": 0.15}, "sensors": {"thresholds": [1.0, 2.5]},
          "start": "random", "start_clearance": 1.0,
          "teacher": {"kind": "policy", "policies": "levels", "schedule": [[0, "avoid"], [1200, "approach"], [2400, "avoid"]],
                      "duty": [240, 180]},
          "learner": {"kind": "state", "change_states": 1, "generalizer": "tree", "mirror": [0, 2, 1],
                      "mapped_expert": false, "recall_by_generalizer": true}})"},
      {"preference_tjunction", R"({"name": "preference_tjunction", "arena": "t_junction", "duration_s": 300,
          "robot": {"speed": 0.3, "turn_rate_deg": 45},
          "teacher": {"kind": "preference", "schedule": [[0, "right"], [150, "left"]], "teaches": "junctions"},
          "learner": {"kind": "preference"}})"},
      {"preference_corridor", R"({"name": "preference_corridor", "arena": "corridor", "duration_s": 225,
          "robot": {"speed": 0.3, "turn_rate_deg": 45},
          "teacher": {"kind": "preference", "schedule": [[0, "forward"], [75, "left"], [150, "right"]], "teaches": "stated"},
          "learner": {"kind": "preference"}})"},
      {"preference_peoplebot", R"({"name": "preference_peoplebot", "arena": "peoplebot_corridor", "duration_s": 225,
          "rate_hz": 5, "robot": {"speed": 0.09, "turn_rate_deg": 15},
          "teacher": {"kind": "preference", "schedule": [[0, "forward"], [75, "left"], [150, "right"]], "teaches": "stated"},
          "learner": {"kind": "preference"}})"},
  };
  return texts;
}

// The learner must have a behavior for every datum the teacher gives it, or the run stops with an
// error at the first one it cannot take. A policy teacher, and a preference teacher teaching its
// route, demonstrate every command (forward, left, right); a labelling preference teacher
// (junctions, stated) gives its schedule's preferences, and with an error rate any behavior of the
// world (falsified labels are uniform over the world's three).
void check_learner_behaviors(const ScenarioSpec& s) {
  const char* names[] = {"forward", "left", "right"};
  int needed = 3;
  std::string why = "a " + s.teacher.kind + " teacher";
  if (s.teacher.kind == "preference" && s.teacher.teaches != PreferenceTeaching::route) {
    why += " teaching '" + std::string(to_string(s.teacher.teaches)) + "'";
    if (s.teacher.error_rate > 0) {
      why += " with an error rate";
    } else {
      needed = 1;
      for (const auto& entry : s.teacher.preference_schedule) needed = std::max(needed, entry.second + 1);
      why += " with this schedule";
    }
  } else if (s.teacher.kind == "preference") {
    why += " teaching its 'route'";
  }
  if (s.behaviors < needed) {
    std::string shown;
    for (int b = 0; b < needed && b < 3; ++b) shown += std::string(b ? ", " : "") + names[b];
    throw std::invalid_argument("field 'learner.behaviors': " + std::to_string(s.behaviors) + " is too few: " + why +
                                " demonstrates behaviors 0 to " + std::to_string(needed - 1) + " (" + shown +
                                "); allowed are at least " + std::to_string(std::max(needed, 2)));
  }
}

Policy policy_of(const json& v, const std::string& where) { return policy_from_name(strict_value<std::string>(v, where)); }

TeacherSpec parse_teacher(const json& j) {
  check_keys(j, {"kind", "schedule", "near", "episode_timeout", "teaches", "duty", "error_rate", "answers", "response_delay_s",
                 "correction", "policies"}, "teacher");
  TeacherSpec t;
  t.kind = strict_field(j, "kind", t.kind, "teacher");
  if (t.kind != "policy" && t.kind != "preference") {
    throw std::invalid_argument("teacher kind '" + t.kind + "' is unknown: allowed are 'policy', 'preference'");
  }
  if (j.contains("schedule")) {
    PolicyTeacher::Schedule policy;
    PreferenceTeacher::Schedule preference;
    const json& schedule = j.at("schedule");
    if (!schedule.is_array()) throw std::invalid_argument("teacher.schedule must be an array of [when, what] pairs");
    for (std::size_t i = 0; i < schedule.size(); ++i) {
      const json& entry = schedule[i];
      const std::string at = "teacher.schedule[" + std::to_string(i) + "]";
      if (!entry.is_array() || entry.size() != 2) throw std::invalid_argument(at + ": entries are [when, what] pairs");
      if (t.kind == "policy") {
        const auto step = strict_value<std::int64_t>(entry.at(0), at + "[0]");
        if (step < 0) throw std::invalid_argument("field '" + at + "[0]': expected a tick >= 0, got " + std::to_string(step));
        policy.emplace_back(step, policy_of(entry.at(1), at + "[1]"));
      } else {
        const double when = strict_value<double>(entry.at(0), at + "[0]");
        if (when < 0) throw std::invalid_argument("field '" + at + "[0]': expected a time >= 0 s");
        preference.emplace_back(when, behavior_from_name(strict_value<std::string>(entry.at(1), at + "[1]")));
      }
    }
    if (t.kind == "policy") t.policy_schedule = std::move(policy);
    else t.preference_schedule = std::move(preference);
  }
  t.near = strict_field(j, "near", t.near, "teacher");
  t.episode_timeout = strict_field(j, "episode_timeout", t.episode_timeout, "teacher");
  if (j.contains("teaches")) {
    if (t.kind != "preference") throw std::invalid_argument("teacher.teaches applies to a preference teacher only");
    t.teaches = parse_preference_teaching(strict_value<std::string>(j.at("teaches"), "teacher.teaches"));
  }
  if (j.contains("duty")) {
    const json& d = j.at("duty");
    if (!d.is_array() || d.size() != 2) throw std::invalid_argument("teacher.duty is [period_s, on_s]");
    t.duty_period = strict_value<double>(d.at(0), "teacher.duty[0]");
    t.duty_on = strict_value<double>(d.at(1), "teacher.duty[1]");
  }
  t.error_rate = strict_field(j, "error_rate", t.error_rate, "teacher");
  if (j.contains("answers")) {
    const std::string answers = strict_value<std::string>(j.at("answers"), "teacher.answers");
    if (answers != "always" && answers != "asked")
      throw std::invalid_argument("teacher.answers '" + answers + "' is unknown: allowed are 'always', 'asked'");
    t.answers_when_asked = answers == "asked";
  }
  t.response_delay_s = strict_field(j, "response_delay_s", t.response_delay_s, "teacher");
  t.correction = strict_field(j, "correction", t.correction, "teacher");
  if (j.contains("policies")) {
    if (t.kind != "policy") throw std::invalid_argument("teacher.policies applies to a policy teacher only");
    t.policies = policy_set_from_name(strict_value<std::string>(j.at("policies"), "teacher.policies"));
  }
  return t;
}

AskConfig parse_ask(const json& j) {
  check_keys(j, {"gate", "evidence", "tau", "margin", "contradiction_ticks", "budget", "budget_window", "cba_confidence",
                 "cba_distance"}, "ask");
  AskConfig a;
  if (j.contains("gate")) a.gate = parse_ask_gate(strict_value<std::string>(j.at("gate"), "ask.gate"));
  a.evidence = strict_field(j, "evidence", a.evidence, "ask");
  a.tau = strict_field(j, "tau", a.tau, "ask");
  a.margin = strict_field(j, "margin", a.margin, "ask");
  a.contradiction_ticks = strict_field(j, "contradiction_ticks", a.contradiction_ticks, "ask");
  a.budget = strict_field(j, "budget", a.budget, "ask");
  a.budget_window = strict_field(j, "budget_window", a.budget_window, "ask");
  a.cba_confidence = strict_field(j, "cba_confidence", a.cba_confidence, "ask");
  a.cba_distance = strict_field(j, "cba_distance", a.cba_distance, "ask");
  a.validate();
  return a;
}

json ask_to_json(const AskConfig& a) {
  return {{"gate", to_string(a.gate)}, {"evidence", a.evidence}, {"tau", a.tau}, {"margin", a.margin},
          {"contradiction_ticks", a.contradiction_ticks}, {"budget", a.budget}, {"budget_window", a.budget_window},
          {"cba_confidence", a.cba_confidence}, {"cba_distance", a.cba_distance}};
}

ScenarioSpec parse_spec(const json& j) {
  check_keys(j, {"name", "arena", "seed", "rate_hz", "duration_s", "pacing", "overrun", "robot", "sensors", "teacher", "learner",
                 "ask", "start", "start_clearance"},
             "scenario");
  ScenarioSpec s;
  s.name = strict_field(j, "name", std::string("scenario"), "");
  if (!j.contains("arena")) throw std::invalid_argument("scenario: the field 'arena' (a built-in name or a path) is required");
  s.arena = strict_value<std::string>(j.at("arena"), "arena");
  s.seed = strict_field(j, "seed", s.seed, "");
  s.rate_hz = strict_field(j, "rate_hz", s.rate_hz, "");
  s.duration_s = strict_field(j, "duration_s", s.duration_s, "");
  s.pacing = parse_pacing(strict_field(j, "pacing", std::string(to_string(s.pacing)), ""));
  s.overrun = parse_overrun(strict_field(j, "overrun", std::string(to_string(s.overrun)), ""));
  if (!(s.duration_s >= 0.0 && std::isfinite(s.duration_s))) throw std::invalid_argument("scenario: duration_s must be >= 0");
  if (j.contains("robot")) {
    const json& r = j.at("robot");
    check_keys(r, {"speed", "turn_rate_deg", "turn_speed"}, "robot");
    s.world.speed = strict_field(r, "speed", s.world.speed, "robot");
    s.world.turn_rate_deg = strict_field(r, "turn_rate_deg", s.world.turn_rate_deg, "robot");
    s.world.turn_speed = strict_field(r, "turn_speed", s.world.turn_speed, "robot");
  }
  if (j.contains("sensors")) {
    const json& r = j.at("sensors");
    check_keys(r, {"noise_std", "dropout", "thresholds"}, "sensors");
    s.world.sensors.noise_std = strict_field(r, "noise_std", s.world.sensors.noise_std, "sensors");
    s.world.sensors.dropout = strict_field(r, "dropout", s.world.sensors.dropout, "sensors");
    if (r.contains("thresholds")) {
      const json& th = r.at("thresholds");
      if (!th.is_array()) throw std::invalid_argument("field 'sensors.thresholds': expected an array of numbers, got " + describe_json(th));
      std::vector<double> thresholds;
      for (std::size_t i = 0; i < th.size(); ++i) thresholds.push_back(strict_value<double>(th[i], "sensors.thresholds[" + std::to_string(i) + "]"));
      s.world.discretizer = Discretizer(thresholds);
    }
  }
  s.world.validate();
  if (j.contains("teacher")) s.teacher = parse_teacher(j.at("teacher"));
  if (j.contains("learner")) {
    const json& l = j.at("learner");
    check_keys(l, {"kind", "behaviors", "rule", "capacity", "change_states", "change_window", "modes", "recall_states", "merge_states",
                   "distance", "temperature", "mirror", "generalizer", "mapped_expert", "recall_by_generalizer"}, "learner");
    s.learner = strict_field(l, "kind", s.learner, "learner");
    if (s.learner != "policy" && s.learner != "state" && s.learner != "preference") {
      throw std::invalid_argument("learner kind '" + s.learner + "' is unknown: allowed are 'policy', 'state', 'preference'");
    }
    s.behaviors = strict_field(l, "behaviors", s.behaviors, "learner");
    if (l.contains("rule")) s.rule = rule_from_json(l.at("rule"));
    for (const char* key : {"capacity", "change_states", "change_window", "modes", "recall_states", "merge_states", "distance", "temperature",
                            "mirror", "generalizer", "mapped_expert", "recall_by_generalizer"}) {
      if (l.contains(key) && s.learner != "state") {
        throw std::invalid_argument(std::string("learner.") + key + " applies to the 'state' learner only");
      }
    }
    s.state.capacity = strict_field(l, "capacity", s.state.capacity, "learner");
    s.state.change_states = strict_field(l, "change_states", s.state.change_states, "learner");
    s.state.change_window = strict_field(l, "change_window", s.state.change_window, "learner");
    s.state.modes = strict_field(l, "modes", s.state.modes, "learner");
    s.state.recall_states = strict_field(l, "recall_states", s.state.recall_states, "learner");
    s.state.merge_states = strict_field(l, "merge_states", s.state.merge_states, "learner");
    if (l.contains("distance")) s.state.distance = distance_from_name(strict_field(l, "distance", std::string(), "learner"));
    s.state.temperature = strict_field(l, "temperature", s.state.temperature, "learner");
    if (l.contains("mirror")) s.state.mirror = strict_vector<int>(l.at("mirror"), "learner.mirror");
    if (l.contains("generalizer")) s.state.generalizer = generalizer_from_name(strict_field(l, "generalizer", std::string(), "learner"));
    s.state.mapped_expert = strict_field(l, "mapped_expert", s.state.mapped_expert, "learner");
    s.state.recall_by_generalizer = strict_field(l, "recall_by_generalizer", s.state.recall_by_generalizer, "learner");
    s.state.validate();
  }
  s.start = strict_field(j, "start", s.start, "");
  if (s.start != "arena" && s.start != "random") {
    throw std::invalid_argument("start '" + s.start + "' is unknown: allowed are 'arena', 'random'");
  }
  s.start_clearance = strict_field(j, "start_clearance", s.start_clearance, "");
  if (!(s.start_clearance >= 0.0 && std::isfinite(s.start_clearance))) {
    throw std::invalid_argument("start_clearance must be finite and >= 0 metres");
  }
  if (j.contains("ask")) s.ask = parse_ask(j.at("ask"));
  if (s.teacher.answers_when_asked && !s.ask) s.ask = AskConfig{};
  LoopConfig{s.rate_hz, s.pacing, s.overrun, 1}.validate();
  check_learner_behaviors(s);
  return s;
}

}  // namespace

std::int64_t ScenarioSpec::ticks() const { return static_cast<std::int64_t>(std::llround(duration_s * rate_hz)); }

std::string ScenarioSpec::to_json() const {
  json schedule = json::array();
  if (teacher.kind == "policy") {
    for (const auto& [step, p] : teacher.policy_schedule) schedule.push_back({step, policy_name(p)});
  } else {
    const char* names[] = {"forward", "left", "right"};
    for (const auto& [t, b] : teacher.preference_schedule) schedule.push_back({t, b >= 0 && b < 3 ? names[b] : "forward"});
  }
  json j = {
      {"name", name}, {"arena", arena}, {"seed", seed}, {"rate_hz", rate_hz}, {"duration_s", duration_s},
      {"pacing", to_string(pacing)}, {"overrun", to_string(overrun)},
      {"robot", {{"speed", world.speed}, {"turn_rate_deg", world.turn_rate_deg}, {"turn_speed", world.turn_speed}}},
      {"sensors", {{"noise_std", world.sensors.noise_std}, {"dropout", world.sensors.dropout},
                   {"thresholds", world.discretizer.thresholds()}}},
      {"teacher", {{"kind", teacher.kind}, {"schedule", schedule}, {"near", teacher.near},
                   {"episode_timeout", teacher.episode_timeout}, {"duty", {teacher.duty_period, teacher.duty_on}},
                   {"error_rate", teacher.error_rate}}},
      {"learner", {{"kind", learner}, {"behaviors", behaviors}, {"rule", rule_to_json(rule)}}}};
  if (teacher.kind == "preference") j["teacher"]["teaches"] = to_string(teacher.teaches);
  if (teacher.answers_when_asked) {
    j["teacher"]["answers"] = "asked";
    j["teacher"]["response_delay_s"] = teacher.response_delay_s;
    j["teacher"]["correction"] = teacher.correction;
  }
  if (ask) j["ask"] = ask_to_json(*ask);
  if (teacher.policies != PolicySet::near) j["teacher"]["policies"] = policy_set_name(teacher.policies);
  if (learner == "state") {
    j["learner"]["capacity"] = state.capacity;
    j["learner"]["change_states"] = state.change_states;
    j["learner"]["change_window"] = state.change_window;
    j["learner"]["modes"] = state.modes;
    j["learner"]["recall_states"] = state.recall_states;
    j["learner"]["merge_states"] = state.merge_states;
    j["learner"]["distance"] = distance_name(state.distance);
    j["learner"]["temperature"] = state.temperature;
    j["learner"]["mirror"] = state.mirror;
    j["learner"]["generalizer"] = generalizer_name(state.generalizer);
    j["learner"]["mapped_expert"] = state.mapped_expert;
    j["learner"]["recall_by_generalizer"] = state.recall_by_generalizer;
  }
  if (start != "arena") {
    j["start"] = start;
    j["start_clearance"] = start_clearance;
  }
  return j.dump(1);
}

ScenarioSpec parse_scenario(const std::string& json_text, const std::string& source) {
  if (const std::string deep = json_depth_problem(json_text); !deep.empty())
    throw std::invalid_argument("scenario " + source + ": " + deep);
  try {
    return parse_spec(json::parse(json_text));
  } catch (const json::exception& e) {
    throw std::invalid_argument("scenario " + source + ": " + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("scenario " + source + ": " + e.what());
  }
}

const std::vector<std::string>& builtin_scenario_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& item : builtin_texts()) n.push_back(item.first);
    return n;
  }();
  return names;
}

const std::vector<std::pair<std::string, std::string>>& scenario_aliases() {
  // Old names that stay accepted: the reproduce target preference-junction ran preference_tjunction.
  static const std::vector<std::pair<std::string, std::string>> aliases = {
      {"preference_junction", "preference_tjunction"},
  };
  return aliases;
}

namespace {
std::string suggestion(const std::string& name) { return name.empty() ? "" : " (did you mean '" + name + "'?)"; }
std::string underscored(std::string name) {
  std::replace(name.begin(), name.end(), '-', '_');
  return name;
}
}  // namespace

std::string canonical_scenario_name(const std::string& name) {
  const std::string n = underscored(name);
  if (builtin_texts().count(n) != 0) return n;
  for (const auto& [alias, canonical] : scenario_aliases()) {
    if (alias == n) return canonical;
  }
  return "";
}

std::string closest_scenario_name(const std::string& name) {
  std::vector<std::string> candidates = builtin_scenario_names();
  for (const auto& item : scenario_aliases()) candidates.push_back(item.first);
  const std::string best = closest_name(underscored(name), candidates);
  return best.empty() ? best : canonical_scenario_name(best);
}

ScenarioSpec find_scenario(const std::string& name_or_path) {
  const auto it = builtin_texts().find(name_or_path);
  if (it != builtin_texts().end()) return parse_scenario(it->second, "'" + name_or_path + "'");
  // Another spelling or an old name (never a path: those have '/' or an extension).
  if (const std::string canonical = canonical_scenario_name(name_or_path); !canonical.empty()) {
    return parse_scenario(builtin_texts().at(canonical), "'" + canonical + "'");
  }
  if (const std::string p = path_text_problem(name_or_path); !p.empty()) throw std::invalid_argument("scenario: " + p);
  const InputFile file = read_input_file(name_or_path, kMaxScenarioFileBytes);
  if (!file.error.empty() && !file.missing)
    throw std::invalid_argument("scenario file '" + name_or_path + "' cannot be read: it " +
                                (file.error.rfind("is ", 0) == 0 ? file.error : "gives '" + file.error + "'"));
  if (!file.error.empty()) {
    std::string names;
    for (const auto& n : builtin_scenario_names()) names += (names.empty() ? "" : ", ") + n;
    throw std::invalid_argument("scenario '" + name_or_path + "' is neither a built-in scenario (" + names +
                                ") nor a readable file" + suggestion(closest_scenario_name(name_or_path)));
  }
  return parse_scenario(file.text, "file '" + name_or_path + "'");
}

ScenarioSpec find_scenario(const std::string& name_or_path, const ScenarioOverrides& o) {
  return apply_overrides(find_scenario(name_or_path), o);
}

ScenarioSpec apply_overrides(ScenarioSpec spec, const ScenarioOverrides& o) {
  if (o.seed) spec.seed = *o.seed;
  if (o.duration_s) spec.duration_s = *o.duration_s;
  if (o.rate_hz) spec.rate_hz = *o.rate_hz;
  if (o.pacing) spec.pacing = *o.pacing;
  if (o.overrun) spec.overrun = *o.overrun;
  if (!(spec.duration_s >= 0.0 && std::isfinite(spec.duration_s))) {
    throw std::invalid_argument("duration_s = " + std::to_string(spec.duration_s) + " is not allowed: it must be >= 0");
  }
  LoopConfig{spec.rate_hz, spec.pacing, spec.overrun, 1}.validate();
  return spec;
}

Pose random_start(const Arena& arena, std::uint64_t seed, double clearance) {
  Rng rng(mix_seed(seed, 0x5374617274ULL));  // "Start": independent of the world's own streams
  const double x0 = arena.xmin + clearance, x1 = arena.xmax - clearance;
  const double y0 = arena.ymin + clearance, y1 = arena.ymax - clearance;
  if (!(x1 > x0 && y1 > y0)) {
    throw std::invalid_argument("start 'random': the arena is too small for start_clearance " + std::to_string(clearance) + " m");
  }
  for (int attempt = 0; attempt < 10000; ++attempt) {
    const double x = x0 + (x1 - x0) * rng.uniform(), y = y0 + (y1 - y0) * rng.uniform();
    const double heading = (2.0 * rng.uniform() - 1.0) * kPi;
    bool clear = true;
    for (const Obstacle& o : arena.obstacles) {  // distance to the obstacle's bounding box
      double lx = 1e300, ly = 1e300, hx = -1e300, hy = -1e300;
      for (const Point& p : o.outline) lx = std::min(lx, p.x), ly = std::min(ly, p.y), hx = std::max(hx, p.x), hy = std::max(hy, p.y);
      const double dx = std::max({lx - x, 0.0, x - hx}), dy = std::max({ly - y, 0.0, y - hy});
      clear = clear && std::hypot(dx, dy) >= clearance;
    }
    for (const WandererSpec& w : arena.wanderers) {
      clear = clear && std::hypot(w.position.x - x, w.position.y - y) >= clearance + w.radius;
    }
    if (clear) return Pose{x, y, heading};
  }
  throw std::invalid_argument("start 'random': no pose in the arena keeps start_clearance " + std::to_string(clearance) + " m");
}

namespace {

// learner.mirror says the world is left-right symmetric: sensor i and n-1-i must be mirror images
// (angle and lateral offset negated, the same forward offset and thresholds), else a mirrored state
// is not what the robot would see in a mirror.
void check_mirror_symmetric(const World& world) {
  const auto& mounts = world.config().sensors.mounts;
  const std::size_t n = mounts.size();
  const Discretizer& disc = world.discretizer();
  for (std::size_t i = 0; i < n; ++i) {
    const SensorMount &a = mounts[i], &b = mounts[n - 1 - i];
    const bool same_place = std::abs(a.angle_deg + b.angle_deg) < 1e-9 && std::abs(a.y + b.y) < 1e-9 && std::abs(a.x - b.x) < 1e-9;
    const bool same_levels = disc.shared() || disc.thresholds(i) == disc.thresholds(n - 1 - i);
    if (!same_place || !same_levels) {
      throw std::invalid_argument("learner.mirror needs sensors placed symmetrically about the heading: sensor " + std::to_string(i) +
                                  " (" + std::to_string(a.angle_deg) + " deg) and sensor " + std::to_string(n - 1 - i) + " (" +
                                  std::to_string(b.angle_deg) + " deg) are not mirror images" +
                                  (same_place ? " (their thresholds differ)" : "") + "; leave mirror out for this world");
    }
  }
}

}  // namespace

Scenario::Scenario(const ScenarioSpec& spec) : spec_(spec) {
  check_learner_behaviors(spec_);
  Arena arena = find_arena(spec_.arena);
  if (spec_.start == "random") arena.start = random_start(arena, spec_.seed, spec_.start_clearance);
  world_ = std::make_unique<World>(std::move(arena), spec_.world, spec_.seed);
  const TeacherSpec& t = spec_.teacher;
  if (t.kind == "policy") {
    auto teacher = std::make_unique<PolicyTeacher>(t.policy_schedule, t.near, 20.0, spec_.seed);
    if (t.policies == PolicySet::levels) PolicyTeacher::check_levels(*world_);
    teacher->set_policies(t.policies);
    teacher_ = std::move(teacher);
  } else {
    teacher_ = std::make_unique<PreferenceTeacher>(t.preference_schedule, t.episode_timeout, spec_.seed, t.teaches);
  }
  teacher_->set_duty(t.duty_period, t.duty_on);
  teacher_->set_error_rate(t.error_rate);
  if (t.answers_when_asked) asking_teacher_ = std::make_unique<AskingTeacher>(*teacher_, t.response_delay_s, t.correction, spec_.seed);
  if (spec_.learner == "policy") {
    learner_ = std::make_unique<PolicyLearner>(spec_.behaviors, world_->discretizer().cardinalities(world_->sensor_count()),
                                               spec_.rule);
  } else if (spec_.learner == "state") {
    if (!spec_.state.mirror.empty()) check_mirror_symmetric(*world_);
    learner_ = std::make_unique<StateLearner>(spec_.behaviors, world_->discretizer().cardinalities(world_->sensor_count()),
                                              spec_.rule, spec_.state);
  } else {
    learner_ = std::make_unique<PreferenceLearner>(spec_.behaviors, spec_.rule);
  }
  if (spec_.ask) ask_ = std::make_unique<AskRule>(*spec_.ask, *learner_);
  build_loop(LoopConfig{spec_.rate_hz, spec_.pacing, spec_.overrun, 4096});
}

void Scenario::build_loop(const LoopConfig& config) {
  loop_ = std::make_unique<ControlLoop>(*world_, *learner_, teacher(), config);
  loop_->set_ask_rule(ask_.get());
}

void Scenario::replace_learner(std::unique_ptr<Learner> learner) {
  if (!learner) throw std::invalid_argument("replace_learner: the learner is null");
  if (learner->type_name() != learner_->type_name()) {
    throw std::invalid_argument("the checkpoint holds a " + learner->type_name() + " but the scenario's learner is a " +
                                learner_->type_name());
  }
  const LoopConfig config = loop_->config();
  learner_ = std::move(learner);
  build_loop(config);  // the loop checks the loaded learner against the world again
}

}  // namespace rapidadapt
