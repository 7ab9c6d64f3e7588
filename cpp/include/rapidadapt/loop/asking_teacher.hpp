#pragma once
// A user who answers only when the robot asks (design.md §4.12, §6). It wraps the scenario's own
// teacher (the base), which goes on deciding every tick, so routes, schedules and generators run
// exactly as they would with a teacher at the joystick all the time; what changes is what reaches
// the robot:
//  - a request (robot_request(true, ...) before command()) is answered `response_delay_s` later
//    with the base's demonstration for the state the robot is in then; after that the user stays
//    at the joystick and answers every tick on which the robot goes on asking, until the first
//    tick without a request;
//  - correction mode: on a tick without an answer, when the base would demonstrate something other
//    than what the robot is about to do (its choice), the user steps in unasked with probability
//    `correction` (drawn from this teacher's own generator, seeded from the base's seed);
//  - a base that labels (a preference teacher stating its preference while it drives the route)
//    keeps driving; only its label waits for a request. Any other base drives only when it answers:
//    otherwise the robot drives itself.
// last_decision() and last_alternative() are the base's, on every tick, so the measures that use
// them (design.md §9) are the same as with an always-teaching user.
#include <cstdint>
#include <optional>

#include "rapidadapt/common/rng.hpp"
#include "rapidadapt/loop/teacher.hpp"

namespace rapidadapt {

class AskingTeacher final : public Teacher {
 public:
  // base must outlive this teacher. response_delay_s >= 0; correction in [0, 1].
  AskingTeacher(Teacher& base, double response_delay_s = 0.0, double correction = 0.0, std::uint64_t seed = 0);

  std::optional<int> command(double t, const World& world) override;
  bool episode_over(double t, const World& world) override { return base_.episode_over(t, world); }
  void robot_request(bool asked, int robot_choice) override;

  Teacher& base() { return base_; }
  double response_delay_s() const { return delay_s_; }
  double correction() const { return correction_; }
  bool answered() const { return answered_; }    // the last command() answered a request
  bool corrected() const { return corrected_; }  // the last command() was an unasked correction
  std::int64_t requests() const { return requests_; }  // requests opened (not every asking tick)

 protected:
  std::optional<int> decide(double, const World&) override { return std::nullopt; }  // command() does it all

 private:
  Teacher& base_;
  double delay_s_, correction_;
  Rng rng_;
  bool asked_ = false, pending_ = false, engaged_ = false, answered_ = false, corrected_ = false;
  int robot_choice_ = -1;
  double asked_at_ = 0.0;
  std::int64_t requests_ = 0;
};

}  // namespace rapidadapt
