#pragma once
// The simulated user at the joystick. command(t, world) returns the behavior the user demonstrates
// now, or nothing when the user is not teaching (the robot then drives itself). Around the
// teacher's own decide() it applies a teaching duty cycle (the user lets go for part of every
// period) and an error rate (now and then the user pushes a wrong, uniformly chosen other behavior).
// What the learner is given is the demonstration: by default the command itself; a teacher may
// instead demonstrate a label of its own (a preference teacher teaches its junction choice only at
// junctions, or states its preference all along while it drives the route); the error rate then
// falsifies the label, not the driving.
// Trials: after each tick the caller asks episode_over(t, world); when true the trial is over and
// the caller puts the robot back with world.restart(). Nothing here allocates per call.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "rapidadapt/common/rng.hpp"
#include "rapidadapt/world/world.hpp"

namespace rapidadapt {

class Teacher {
 public:
  virtual ~Teacher() = default;

  // Virtual so that a teacher wrapping another (AskingTeacher, loop/asking_teacher.hpp) can answer
  // only when asked; a subclass that overrides it reports what it did through record().
  virtual std::optional<int> command(double t, const World& world);
  virtual bool episode_over(double /*t*/, const World& /*world*/) { return false; }

  // Teaching while fmod(t, period) < on; period 0 means always (the default).
  void set_duty(double period, double on);
  // Probability in [0, 1] that a demonstration is replaced by another behavior.
  void set_error_rate(double p);
  void reseed(std::uint64_t seed) { rng_.seed_with(seed); }

  bool teaching(double t) const;
  // The datum the last command() gave the learner (nothing: no learning this tick).
  std::optional<int> last_demonstration() const { return last_demonstration_; }
  double error_rate() const { return error_rate_; }
  double duty_period() const { return duty_period_; }
  double duty_on() const { return duty_on_; }
  std::int64_t steps() const { return steps_; }  // calls of command() so far
  // What the user wanted at the last command(), teaching or not and before any error: the
  // policy's own answer for the visited state (-1: none). Measures of policy adaptation use it.
  int last_decision() const { return last_decision_; }
  // What the user's previous preference or policy would have wanted at the last command() (-1:
  // none, or a teacher that does not say). Where it differs from last_decision(), the state tells
  // which of the two the robot follows: the measure of policy adaptation counts only those.
  int last_alternative() const { return last_alternative_; }
  // True when the demonstration is a label of its own rather than the command (labels()).
  bool labelling() const { return labels(); }
  // Asking (design.md §4.12): before command(), a loop with an ask rule tells the teacher whether
  // the robot asks now and what it would do on its own. Only AskingTeacher listens.
  virtual void robot_request(bool /*asked*/, int /*robot_choice*/) {}

 protected:
  // For an overriding command(): one step done, with this decision, alternative and datum.
  void record(int decision, int alternative, std::optional<int> demonstration) {
    ++steps_;
    last_decision_ = decision;
    last_alternative_ = alternative;
    last_demonstration_ = demonstration;
  }
  explicit Teacher(std::uint64_t seed = 0) : rng_(seed) {}
  // What the user wants now (called on every command(), teaching or not, so a scripted teacher
  // keeps track of the route). Return nothing to demonstrate nothing.
  virtual std::optional<int> decide(double t, const World& world) = 0;
  // The previous preference's or policy's answer for the current state; -1 if there is none.
  virtual int alternative(double /*t*/, const World& /*world*/) { return -1; }
  // When labels(): the datum for the learner instead of the command (called only while teaching);
  // nothing: no datum this tick.
  virtual std::optional<int> label(double /*t*/, const World& /*world*/) { return std::nullopt; }
  // True when label() replaces the command as the demonstration.
  virtual bool labels() const { return false; }

 private:
  Rng rng_;
  double duty_period_ = 0.0, duty_on_ = 0.0, error_rate_ = 0.0;
  std::int64_t steps_ = 0;
  int last_decision_ = -1;
  int last_alternative_ = -1;
  std::optional<int> last_demonstration_;
};

// Drives along the arena's route: holds its heading, takes every forced turn (regions of kind
// "turn"), takes its preferred turn at junctions, and ends the trial in a goal region (or after
// episode_timeout seconds, counted as a failure). The preference follows a schedule of
// (from time t in seconds, behavior at junctions: World::kLeft, kRight or kForward) entries.
//
// What it teaches (PreferenceTeaching):
//  route      every command, the route's forward and forced turns included;
//  junctions  its preference, on every tick the robot spends in a junction region before leaving
//             it (the thesis' junction experiment: data are junction decisions, not the way there);
//  stated     its preference on every tick while it drives the route (the thesis' corridor
//             experiments, where the user tells the preference while the robot runs).
enum class PreferenceTeaching { route, junctions, stated };
PreferenceTeaching parse_preference_teaching(const std::string& name);  // "route" | "junctions" | "stated"
const char* to_string(PreferenceTeaching t);

class PreferenceTeacher : public Teacher {
 public:
  using Schedule = std::vector<std::pair<double, int>>;
  explicit PreferenceTeacher(Schedule schedule = {{0.0, World::kRight}}, double episode_timeout = 600.0,
                             std::uint64_t seed = 0, PreferenceTeaching teaching = PreferenceTeaching::route);
  PreferenceTeaching teaches() const { return teaches_; }

  int preference(double t) const;
  bool episode_over(double t, const World& world) override;
  int trials() const { return trials_; }      // goals reached
  int failures() const { return failures_; }  // timed-out trials
  int last_turn() const { return last_turn_; }  // behavior taken at the last junction, -1 if none yet
  const Schedule& schedule() const { return schedule_; }

  double heading_tolerance_deg = 1.0;  // heading error tolerated before it steers back

 protected:
  std::optional<int> decide(double t, const World& world) override;
  std::optional<int> label(double t, const World& world) override;
  bool labels() const override { return teaches_ != PreferenceTeaching::route; }

 private:
  void new_episode();
  Schedule schedule_;
  PreferenceTeaching teaches_;
  double timeout_;
  bool started_ = false, turning_ = false;
  double target_ = 0.0, last_theta_ = 0.0, turn_dir_ = 0.0, episode_start_ = 0.0;
  std::uint64_t used_regions_ = 0;  // bit i: region i already passed this trial
  int trials_ = 0, failures_ = 0, last_turn_ = -1;
};

// The thesis' policies over the range sensors (4.4), as functions of which sensors read below
// `near` (the discretized state when `near` is the discretizer's threshold): a side weighs more
// when its most frontal near sensor is closer to straight ahead, then when it has more near sensors.
//  avoid    turns away from the heavier side (left sensors: angle > 0); balanced: turns right;
//  approach drives forward when a sensor within front_cone_deg of straight ahead reads near, else
//           turns toward the heavier side (balanced: forward).
// With nothing near both drive forward. (Keyed on the nearest continuous reading instead, avoid
// alternates left and right in front of a wall seen by both front sensors, and no learner over
// sensor states could follow it.) The policy follows a schedule of (from step n, policy) entries,
// steps counted in calls of command() (thesis: avoid, then approach after 200 steps).
enum class Policy { avoid, approach };

// Which pair of policies the teacher follows (scenario: teacher.policies).
//  near    the thesis' pair above, over which ranges read below `near` (the default);
//  levels  the pair of design.md §6.3 over the 8 thesis sensors (+90, +50, +30, +10, -10, -30,
//          -50, -90 deg) discretized into at least 3 levels: level 0 "near", level <= 1 "seen",
//          higher "far". avoid keeps clear of everything; approach goes to a compact thing (a box
//          or a wandering robot: at most 2 of the six sensors within +-50 deg see it), follows or
//          orbits it once near and turns away from wide things (walls) and from anything close in
//          front, so that it never pins itself. Both are functions of the discretized state only.
enum class PolicySet { near, levels };
PolicySet policy_set_from_name(const std::string& name);  // "near" | "levels"
const char* policy_set_name(PolicySet p);

class PolicyTeacher : public Teacher {
 public:
  using Schedule = std::vector<std::pair<std::int64_t, Policy>>;
  explicit PolicyTeacher(Schedule schedule = {{0, Policy::avoid}, {200, Policy::approach}}, double near = 1.0,
                         double front_cone_deg = 20.0, std::uint64_t seed = 0);

  Policy policy(std::int64_t step) const;
  static int act(Policy policy, const World& world, double near, double front_cone_deg);
  // The levels pair (PolicySet::levels) on a discretized state of the 8 thesis sensors.
  static int act_levels(Policy policy, const int* states);
  // Throws std::invalid_argument unless the world has the 8 thesis sensors, each with >= 3 states.
  static void check_levels(const World& world);
  const Schedule& schedule() const { return schedule_; }
  double near() const { return near_; }
  PolicySet policies() const { return set_; }
  // Follow the levels pair (checked against the world at the first command) or the thesis' pair.
  void set_policies(PolicySet set) { set_ = set; }

 protected:
  std::optional<int> decide(double t, const World& world) override;
  int alternative(double t, const World& world) override;

 private:
  int act_now(Policy policy, const World& world) const;
  Schedule schedule_;
  double near_, front_cone_deg_;
  PolicySet set_ = PolicySet::near;
};

// Any function as teacher (e.g. a Python callable).
class FunctionTeacher : public Teacher {
 public:
  using Function = std::function<std::optional<int>(double, const World&)>;
  explicit FunctionTeacher(Function f, std::uint64_t seed = 0);

 protected:
  std::optional<int> decide(double t, const World& world) override { return f_(t, world); }

 private:
  Function f_;
};

}  // namespace rapidadapt

namespace rapidadapt {

// "forward" / "left" / "right" -> World::kForward / kLeft / kRight; anything else throws
// std::invalid_argument naming the allowed names.
int behavior_from_name(const std::string& name);
// "avoid" / "approach".
Policy policy_from_name(const std::string& name);
const char* policy_name(Policy p);

}  // namespace rapidadapt
