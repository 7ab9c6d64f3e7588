#include "rapidadapt/loop/asking_teacher.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rapidadapt {

AskingTeacher::AskingTeacher(Teacher& base, double response_delay_s, double correction, std::uint64_t seed)
    : Teacher(seed), base_(base), delay_s_(response_delay_s), correction_(correction), rng_(seed ^ 0x61736b696e67ULL) {
  if (!(response_delay_s >= 0 && std::isfinite(response_delay_s)))
    throw std::invalid_argument("AskingTeacher: response_delay_s = " + std::to_string(response_delay_s) + " must be >= 0 seconds");
  if (!(correction >= 0 && correction <= 1))
    throw std::invalid_argument("AskingTeacher: correction = " + std::to_string(correction) + " is a probability in [0, 1]");
}

void AskingTeacher::robot_request(bool asked, int robot_choice) {
  asked_ = asked;
  robot_choice_ = robot_choice;
}

std::optional<int> AskingTeacher::command(double t, const World& world) {
  const std::optional<int> command = base_.command(t, world);
  const std::optional<int> datum = base_.last_demonstration();
  answered_ = corrected_ = false;
  if (asked_ && !pending_ && !engaged_) {
    pending_ = true;
    asked_at_ = t;
    ++requests_;
  }
  if (pending_ && t - asked_at_ >= delay_s_ - 1e-9) {
    pending_ = false;
    engaged_ = true;
    answered_ = true;
  } else if (engaged_) {
    if (asked_) answered_ = true;
    else engaged_ = false;
  }
  if (!answered_ && correction_ > 0 && datum && robot_choice_ >= 0 && *datum != robot_choice_) {
    corrected_ = rng_.uniform() < correction_;
  }
  asked_ = false;  // a request holds for one tick
  const bool gives = (answered_ || corrected_) && datum.has_value();
  record(base_.last_decision(), base_.last_alternative(), gives ? datum : std::nullopt);
  if (base_.labelling()) return command;  // the user drives the route all along; only the label waits
  return gives ? command : std::nullopt;
}

}  // namespace rapidadapt
