#pragma once
// A scenario: everything one run needs (arena, robot, sensors, teacher and its schedule, learner
// and its keeping rule, rate, pacing, duration, seed), from a JSON document or by built-in name.
// Scenario owns the world, learner, teacher and control loop built from it.
//
// JSON (every field optional but the arena; unknown fields are errors):
// { "name": "...", "arena": "static_obstacle" | "path/to/arena.json", "seed": 1,
//   "rate_hz": 20, "duration_s": 600, "pacing": "virtual" | "realtime", "overrun": "skip" | "late",
//   "robot":   { "speed": 0.09, "turn_rate_deg": 15, "turn_speed": 0 },
//   "sensors": { "noise_std": 0, "dropout": 0, "thresholds": [1.0] },
//   "teacher": { "kind": "policy", "schedule": [[0, "avoid"], [200, "approach"]], "near": 1.0,
//                "duty": [period_s, on_s], "error_rate": 0 }
//           or { "kind": "preference", "schedule": [[0, "right"], [75, "left"]], "episode_timeout": 600,
//                "teaches": "route" | "junctions" | "stated", ... },
//   "learner": { "kind": "policy" | "state" | "preference", "behaviors": 3, "rule": { "kind": "significance", ... },
//                "capacity": 1024, "change_states": 2, "change_window": 200, "modes": 4, "recall_states": 2,
//                "merge_states": 8 (the last six: "state" only) },
//   "ask":     { "gate": "thesis" | "cba" | "thrifty" | "never", "evidence": 3, "tau": 0.95, ... },
//   "start": "arena" | "random", "start_clearance": 1.0 }
// Asking (design.md §4.12): "ask" gives the loop an ask rule (learning/ask.hpp, AskConfig's
// fields); the teacher's "answers": "asked" (with "response_delay_s", "correction") makes the
// user answer only when asked (loop/asking_teacher.hpp) and implies an ask rule (defaults when
// "ask" is absent). Neither appears in to_json() unless it is on.
// teacher.policies ("near" | "levels", policy teachers only) picks the policy pair (teacher.hpp).
// "start": "random" draws the robot's start pose from the seed: uniform over the arena's bounds
// inset by start_clearance metres, at least that far from every obstacle and wanderer start, with
// a uniform heading. Fields at their defaults are left out of to_json(), so older scenarios
// serialise as before.
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "rapidadapt/learning/state_learner.hpp"
#include "rapidadapt/loop/control_loop.hpp"

namespace rapidadapt {

struct TeacherSpec {
  std::string kind = "policy";  // "policy" | "preference"
  PolicyTeacher::Schedule policy_schedule{{0, Policy::avoid}, {200, Policy::approach}};
  PreferenceTeacher::Schedule preference_schedule{{0.0, World::kRight}};
  double near = 1.0;
  double episode_timeout = 600.0;
  PreferenceTeaching teaches = PreferenceTeaching::route;
  double duty_period = 0.0, duty_on = 0.0;
  double error_rate = 0.0;
  bool answers_when_asked = false;  // "answers": "asked" (default "always")
  double response_delay_s = 0.0;
  double correction = 0.0;          // probability of an unasked correction of a wrong robot action
  PolicySet policies = PolicySet::near;
};

struct ScenarioSpec {
  std::string name;
  std::string arena;
  std::uint64_t seed = 1;
  double rate_hz = 20.0;
  double duration_s = 600.0;
  Pacing pacing = Pacing::virtual_time;
  Overrun overrun = Overrun::skip;
  WorldConfig world;
  TeacherSpec teacher;
  std::string learner = "policy";  // "policy" | "state" | "preference"
  int behaviors = 3;
  KeepingRule rule = SignificanceConfig{};
  std::optional<AskConfig> ask;  // the ask rule, if any (always set when the teacher answers when asked)
  StateLearnerConfig state;        // learner "state" only
  std::string start = "arena";     // "arena" | "random"
  double start_clearance = 1.0;    // m, for start "random"

  std::int64_t ticks() const;  // duration_s * rate_hz, rounded
  std::string to_json() const;
};

// A scenario file larger than this is refused.
inline constexpr std::size_t kMaxScenarioFileBytes = std::size_t(16) << 20;
// Throws std::invalid_argument naming the source, the field and what was expected (also for JSON
// nested deeper than kMaxJsonDepth, common/input_files.hpp).
ScenarioSpec parse_scenario(const std::string& json_text, const std::string& source);
// A built-in name (see builtin_scenario_names; also its '-' spelling or an alias, see
// canonical_scenario_name) or a path to a regular JSON file (a FIFO, a device or a folder is
// refused without blocking). A file named like a built-in scenario needs a path: ./policy_static.
ScenarioSpec find_scenario(const std::string& name_or_path);
const std::vector<std::string>& builtin_scenario_names();
// The vocabulary (design.md §7): one name per built-in scenario, lowercase words joined by '_'.
// Every name is also accepted with '-' for '_' (policy-static), and the old names in
// scenario_aliases() (preference_junction, the reproduce target's former name) stand for theirs.
// Aliases are accepted, never listed as primary (--list, --help show builtin_scenario_names()).
const std::vector<std::pair<std::string, std::string>>& scenario_aliases();  // {alias, canonical}
// The built-in name `name` stands for (itself, its '-' spelling or an alias), or "" when none.
std::string canonical_scenario_name(const std::string& name);
// The built-in name closest to a misspelt `name` (aliases count, the canonical name is returned),
// or "" when none is close (common/suggest.hpp).
std::string closest_scenario_name(const std::string& name);

// What a caller may change on a scenario without editing it (command-line options, Python
// keywords). Unset fields keep the scenario's values.
struct ScenarioOverrides {
  std::optional<std::uint64_t> seed;
  std::optional<double> duration_s, rate_hz;
  std::optional<Pacing> pacing;
  std::optional<Overrun> overrun;
};
// find_scenario, then the overrides; throws std::invalid_argument when the result cannot run.
ScenarioSpec find_scenario(const std::string& name_or_path, const ScenarioOverrides& overrides);
// The overrides applied to a spec, checked as find_scenario checks them.
ScenarioSpec apply_overrides(ScenarioSpec spec, const ScenarioOverrides& overrides);
// The start pose of "start": "random" for this arena and seed (throws std::invalid_argument when
// no pose keeps the clearance).
Pose random_start(const Arena& arena, std::uint64_t seed, double clearance);

class Scenario {
 public:
  explicit Scenario(const ScenarioSpec& spec);
  Scenario(const Scenario&) = delete;
  Scenario& operator=(const Scenario&) = delete;

  const ScenarioSpec& spec() const { return spec_; }
  World& world() { return *world_; }
  const World& world() const { return *world_; }
  Teacher& teacher() { return asking_teacher_ ? static_cast<Teacher&>(*asking_teacher_) : *teacher_; }
  AskRule* ask_rule() { return ask_.get(); }
  const AskRule* ask_rule() const { return ask_.get(); }
  ControlLoop& loop() { return *loop_; }
  const ControlLoop& loop() const { return *loop_; }
  // The learner the loop drives; replace_learner() swaps in a loaded checkpoint of the same type.
  Learner& learner() { return *learner_; }
  const Learner& learner() const { return *learner_; }
  void replace_learner(std::unique_ptr<Learner> learner);

 private:
  void build_loop(const LoopConfig& config);
  ScenarioSpec spec_;
  std::unique_ptr<World> world_;
  std::unique_ptr<Teacher> teacher_;
  std::unique_ptr<Teacher> asking_teacher_;  // wraps teacher_ when the user answers only when asked
  std::unique_ptr<AskRule> ask_;
  std::unique_ptr<Learner> learner_;
  std::unique_ptr<ControlLoop> loop_;
};

}  // namespace rapidadapt
