#include "rapidadapt/loop/teacher.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rapidadapt {

// ---------------------------------------------------------------- Teacher

std::optional<int> Teacher::command(double t, const World& world) {
  ++steps_;
  std::optional<int> b = decide(t, world);
  last_decision_ = b ? *b : -1;
  last_alternative_ = alternative(t, world);
  last_demonstration_.reset();
  if (!b || !teaching(t)) return std::nullopt;
  const int n = world.behavior_count();
  auto falsify = [&](int x) {
    if (!(error_rate_ > 0 && n > 1 && rng_.uniform() < error_rate_)) return x;
    const int other = rng_.below(n - 1);
    return other >= x ? other + 1 : other;
  };
  if (labels()) {
    if (const std::optional<int> l = label(t, world)) last_demonstration_ = falsify(*l);
    return b;
  }
  last_demonstration_ = falsify(*b);
  return last_demonstration_;
}

void Teacher::set_duty(double period, double on) {
  if (!std::isfinite(period) || !std::isfinite(on) || period < 0 || on < 0 || (period > 0 && on > period))
    throw std::invalid_argument("Teacher.set_duty: need 0 <= on <= period (seconds), or period = 0 for always; got period=" +
                                std::to_string(period) + ", on=" + std::to_string(on));
  duty_period_ = period;
  duty_on_ = on;
}

void Teacher::set_error_rate(double p) {
  if (!(p >= 0 && p <= 1))
    throw std::invalid_argument("Teacher.set_error_rate: the error rate is a probability in [0, 1], got " + std::to_string(p));
  error_rate_ = p;
}

bool Teacher::teaching(double t) const { return duty_period_ <= 0 || std::fmod(t, duty_period_) < duty_on_; }

// ---------------------------------------------------------------- PreferenceTeacher

namespace {

int turn_behavior(double dir) { return dir > 0 ? World::kLeft : World::kRight; }

void check_behavior(int b, const char* who) {
  if (b != World::kForward && b != World::kLeft && b != World::kRight)
    throw std::invalid_argument(std::string(who) + ": unknown behavior " + std::to_string(b) +
                                " in the schedule; allowed 0 forward, 1 left, 2 right");
}

}  // namespace

PreferenceTeaching parse_preference_teaching(const std::string& name) {
  if (name == "route") return PreferenceTeaching::route;
  if (name == "junctions") return PreferenceTeaching::junctions;
  if (name == "stated") return PreferenceTeaching::stated;
  throw std::invalid_argument("preference teaching '" + name + "' is unknown: allowed are 'route', 'junctions', 'stated'");
}

const char* to_string(PreferenceTeaching t) {
  return t == PreferenceTeaching::route ? "route" : t == PreferenceTeaching::junctions ? "junctions" : "stated";
}

PreferenceTeacher::PreferenceTeacher(Schedule schedule, double episode_timeout, std::uint64_t seed, PreferenceTeaching teaching)
    : Teacher(seed), schedule_(std::move(schedule)), teaches_(teaching), timeout_(episode_timeout) {
  if (schedule_.empty()) throw std::invalid_argument("PreferenceTeacher: the schedule is empty; give at least [(0, right)]");
  for (std::size_t i = 0; i < schedule_.size(); ++i) {
    check_behavior(schedule_[i].second, "PreferenceTeacher");
    if (!std::isfinite(schedule_[i].first) || (i > 0 && !(schedule_[i].first > schedule_[i - 1].first)))
      throw std::invalid_argument("PreferenceTeacher: schedule times must be finite and strictly increasing");
  }
  if (!(episode_timeout > 0)) throw std::invalid_argument("PreferenceTeacher: episode_timeout must be > 0 seconds");
}

int PreferenceTeacher::preference(double t) const {
  int p = schedule_.front().second;
  for (const auto& [from, b] : schedule_)
    if (t >= from) p = b;
  return p;
}

void PreferenceTeacher::new_episode() {
  started_ = turning_ = false;
  used_regions_ = 0;
}

std::optional<int> PreferenceTeacher::decide(double t, const World& world) {
  const Pose p = world.pose();
  if (!started_) {
    started_ = true;
    target_ = last_theta_ = p.theta;
    episode_start_ = t;
  }
  const double stepped = std::abs(wrap_angle(p.theta - last_theta_));
  last_theta_ = p.theta;
  if (turning_) {
    // Stop when the next tick would overshoot by more than it undershoots now.
    const double left = wrap_angle(target_ - p.theta) * turn_dir_;
    if (left > stepped / 2 && left > 1e-9) return turn_behavior(turn_dir_);
    turning_ = false;
  }
  const auto& regions = world.arena().regions;
  const double hx = std::cos(p.theta), hy = std::sin(p.theta);
  for (std::size_t i = 0; i < regions.size() && i < 64; ++i) {
    const Region& r = regions[i];
    if (r.kind == RegionKind::goal || (used_regions_ >> i & 1U) || !r.contains({p.x, p.y})) continue;
    if ((r.center.x - p.x) * hx + (r.center.y - p.y) * hy > 0) continue;  // centre not reached yet
    used_regions_ |= std::uint64_t{1} << i;
    const int b = r.kind == RegionKind::turn ? (r.turn > 0 ? World::kLeft : World::kRight) : preference(t);
    if (r.kind == RegionKind::junction) last_turn_ = b;
    if (b == World::kForward) continue;
    turn_dir_ = b == World::kLeft ? 1.0 : -1.0;
    target_ = wrap_angle(target_ + turn_dir_ * kPi / 2);
    turning_ = true;
    return b;
  }
  const double err = wrap_angle(target_ - p.theta);
  if (std::abs(err) > deg_to_rad(heading_tolerance_deg)) return turn_behavior(err);
  return World::kForward;
}

std::optional<int> PreferenceTeacher::label(double t, const World& world) {
  if (teaches_ == PreferenceTeaching::stated) return preference(t);
  const Pose p = world.pose();
  for (const Region& r : world.arena().regions) {
    if (r.kind == RegionKind::junction && r.contains({p.x, p.y})) return preference(t);
  }
  return std::nullopt;
}

bool PreferenceTeacher::episode_over(double t, const World& world) {
  if (!started_) return false;
  const Pose p = world.pose();
  for (const auto& r : world.arena().regions) {
    if (r.kind == RegionKind::goal && r.contains({p.x, p.y})) {
      ++trials_;
      new_episode();
      return true;
    }
  }
  if (t - episode_start_ > timeout_) {
    ++failures_;
    new_episode();
    return true;
  }
  return false;
}

// ---------------------------------------------------------------- PolicyTeacher

PolicyTeacher::PolicyTeacher(Schedule schedule, double near, double front_cone_deg, std::uint64_t seed)
    : Teacher(seed), schedule_(std::move(schedule)), near_(near), front_cone_deg_(front_cone_deg) {
  if (schedule_.empty()) throw std::invalid_argument("PolicyTeacher: the schedule is empty; give at least [(0, avoid)]");
  for (std::size_t i = 1; i < schedule_.size(); ++i)
    if (!(schedule_[i].first > schedule_[i - 1].first))
      throw std::invalid_argument("PolicyTeacher: schedule steps must be strictly increasing");
  if (!std::isfinite(near) || !(near > 0)) throw std::invalid_argument("PolicyTeacher: near must be finite and > 0 metres");
  if (!(front_cone_deg >= 0 && front_cone_deg <= 180))
    throw std::invalid_argument("PolicyTeacher: front_cone_deg must be in [0, 180]");
}

Policy PolicyTeacher::policy(std::int64_t step) const {
  Policy p = schedule_.front().second;
  for (const auto& [from, q] : schedule_)
    if (step >= from) p = q;
  return p;
}

namespace {

// The side of the robot a set of near sensors weighs on: +1 left, -1 right, 0 balanced. The side
// whose most frontal near sensor is closer to straight ahead weighs more; then the side with more
// near sensors. Only which sensors read near enters, so the policies below are functions of the
// discretized state, which is all a learner over sensor states can ever reproduce.
int heavier_side(const std::vector<double>& ranges, const std::vector<SensorMount>& mounts, double near) {
  double left_front = 1e9, right_front = 1e9;
  int left_count = 0, right_count = 0;
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    if (!(ranges[i] < near)) continue;
    const double a = mounts[i].angle_deg;
    if (a > 0) left_front = std::min(left_front, a), ++left_count;
    else right_front = std::min(right_front, -a), ++right_count;
  }
  if (left_front != right_front) return left_front < right_front ? 1 : -1;
  if (left_count != right_count) return left_count > right_count ? 1 : -1;
  return 0;
}

}  // namespace

int PolicyTeacher::act(Policy policy, const World& world, double near, double front_cone_deg) {
  const auto& ranges = world.ranges();
  const auto& mounts = world.config().sensors.mounts;
  bool any = false, front = false;
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    if (!(ranges[i] < near)) continue;
    any = true;
    front = front || std::abs(mounts[i].angle_deg) <= front_cone_deg;
  }
  if (!any) return World::kForward;
  const int side = heavier_side(ranges, mounts, near);
  if (policy == Policy::avoid) return side < 0 ? World::kLeft : World::kRight;  // balanced: keep right
  if (front) return World::kForward;
  return side > 0 ? World::kLeft : side < 0 ? World::kRight : World::kForward;  // tie: the target is straight ahead
}

namespace {

// Sensor indices of the levels pair: 0..7 = +90, +50, +30, +10, -10, -30, -50, -90 deg.
constexpr int kLevelAngles[8] = {90, 50, 30, 10, -10, -30, -50, -90};
constexpr int kFront[4] = {2, 3, 4, 5};        // +-30, +-10
constexpr int kWide[6] = {1, 2, 3, 4, 5, 6};   // +-50 .. +-30 .. +-10
constexpr int kCentre[2] = {3, 4};             // +-10

// heavier_side over the sensors idx whose level is <= level: +1 left, -1 right, 0 balanced (the
// side whose most frontal such sensor is closer to straight ahead, then the side with more).
template <int N>
int side_of(const int* s, const int (&idx)[N], int level) {
  int left_front = 1000, right_front = 1000, left_count = 0, right_count = 0;
  for (int i : idx) {
    if (s[i] > level) continue;
    const int a = kLevelAngles[i];
    if (a > 0) left_front = std::min(left_front, a), ++left_count;
    else right_front = std::min(right_front, -a), ++right_count;
  }
  if (left_front != right_front) return left_front < right_front ? 1 : -1;
  if (left_count != right_count) return left_count > right_count ? 1 : -1;
  return 0;
}

template <int N>
int count_at_most(const int* s, const int (&idx)[N], int level) {
  int n = 0;
  for (int i : idx) n += s[i] <= level;
  return n;
}

}  // namespace

int PolicyTeacher::act_levels(Policy policy, const int* s) {
  auto near = [s](int i) { return s[i] == 0; };
  auto seen = [s](int i) { return s[i] <= 1; };
  const int L = World::kLeft, R = World::kRight, F = World::kForward;
  const bool long_left = seen(0) && seen(1) && seen(2), long_right = seen(5) && seen(6) && seen(7);
  if (policy == Policy::avoid) {
    // 1. anything near within +-50 deg: turn away from the heavier side (balanced: right);
    // 2. near at +-90 deg on one side only: turn away (keep clear of what it passes);
    // 3. a wall along a side: leave it (as approach does: walls are not what the pair is about);
    // 4. anything seen straight ahead (+-10 deg): turn away from it; 5. else forward.
    if (count_at_most(s, kWide, 0) > 0) return side_of(s, kWide, 0) < 0 ? L : R;
    if (near(0) != near(7)) return near(0) ? R : L;
    if (long_right && !long_left) return L;
    if (long_left && !long_right) return R;
    if (count_at_most(s, kCentre, 1) > 0) return side_of(s, kCentre, 1) < 0 ? L : R;
    return F;
  }
  // approach, first match wins:
  // 1. near in front (+-30, +-10): turn away, never push (this is what makes it orbit);
  if (count_at_most(s, kFront, 0) > 0) return side_of(s, kFront, 0) > 0 ? R : L;
  // 2. a wall along a side (+90, +50, +30 all seen, or the right mirror): leave it;
  if (long_right && !long_left) return L;
  if (long_left && !long_right) return R;
  if (long_left && long_right) return L;
  // 3. passing the end of something close beside: curve around it (the orbit);
  if (near(7) && !near(6)) return R;
  if (near(0) && !near(1)) return L;
  // 4. alongside it: follow it;
  if (near(1) || near(6)) return F;
  // 5. a wide thing ahead (>= 3 of the six sensors within +-50 deg see it): a wall, turn away;
  if (count_at_most(s, kWide, 1) >= 3) return side_of(s, kWide, 1) < 0 ? L : R;
  // 6. a compact thing straight ahead: go to it; 7. on one front side only: turn to it;
  if (seen(3) || seen(4)) return F;
  if (seen(2) != seen(5)) return seen(2) ? L : R;
  // (at +-50 deg only if +-90 does not see it too: that is a wall beside the robot, not a thing)
  if (seen(1) != seen(6) && !(seen(1) && seen(0)) && !(seen(6) && seen(7))) return seen(1) ? L : R;
  // 8. nothing in range: cruise.
  return F;
}

void PolicyTeacher::check_levels(const World& world) {
  if (world.sensor_count() != 8) {
    throw std::invalid_argument("teacher.policies 'levels' needs the 8 thesis sensors; the world has " +
                                std::to_string(world.sensor_count()));
  }
  for (std::size_t i = 0; i < 8; ++i) {
    if (std::lround(world.config().sensors.mounts[i].angle_deg) != kLevelAngles[i]) {
      throw std::invalid_argument("teacher.policies 'levels' needs the sensors at +90, +50, +30, +10, -10, -30, -50, -90 deg");
    }
    if (world.discretizer().cardinality(i) < 3) {
      throw std::invalid_argument("teacher.policies 'levels' needs at least 3 states per sensor (near, mid, far): give "
                                  "sensors.thresholds two values, e.g. [1.0, 2.5]");
    }
  }
}

int PolicyTeacher::act_now(Policy p, const World& world) const {
  if (set_ == PolicySet::levels) return act_levels(p, world.states().data());
  return act(p, world, near_, front_cone_deg_);
}

std::optional<int> PolicyTeacher::decide(double /*t*/, const World& world) {
  return act_now(policy(steps() - 1), world);
}

int PolicyTeacher::alternative(double /*t*/, const World& world) {
  const std::int64_t step = steps() - 1;
  const Policy now = policy(step);
  for (auto it = schedule_.rbegin(); it != schedule_.rend(); ++it) {  // the last different policy before now
    if (it->first <= step && it->second != now) return act_now(it->second, world);
  }
  return -1;
}

// ---------------------------------------------------------------- FunctionTeacher

FunctionTeacher::FunctionTeacher(Function f, std::uint64_t seed) : Teacher(seed), f_(std::move(f)) {
  if (!f_) throw std::invalid_argument("FunctionTeacher: the function is empty");
}

}  // namespace rapidadapt

namespace rapidadapt {

int behavior_from_name(const std::string& name) {
  if (name == "forward") return World::kForward;
  if (name == "left") return World::kLeft;
  if (name == "right") return World::kRight;
  throw std::invalid_argument("unknown behavior name '" + name + "'; allowed: forward, left, right");
}

Policy policy_from_name(const std::string& name) {
  if (name == "avoid") return Policy::avoid;
  if (name == "approach") return Policy::approach;
  throw std::invalid_argument("unknown policy '" + name + "'; allowed: avoid, approach");
}

const char* policy_name(Policy p) { return p == Policy::avoid ? "avoid" : "approach"; }

PolicySet policy_set_from_name(const std::string& name) {
  if (name == "near") return PolicySet::near;
  if (name == "levels") return PolicySet::levels;
  throw std::invalid_argument("unknown teacher policies '" + name + "'; allowed: near, levels");
}

const char* policy_set_name(PolicySet p) { return p == PolicySet::near ? "near" : "levels"; }

}  // namespace rapidadapt
