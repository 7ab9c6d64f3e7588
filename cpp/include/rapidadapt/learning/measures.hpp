#pragma once
// The measures of design.md §9, on per-tick series. A teaching period is the tick range
// [begin, end) during which the teacher demonstrates `label`; its switch is at tick `begin`.
// Results count ticks (multiply by the control period for seconds); -1 means "never".
#include <Eigen/Core>

namespace rapidadapt {

// The index of the largest value, or -1 when the largest is shared: a tie is not a choice, so a
// learner whose counts are tied has not adapted to either behavior (measures use this, not maxCoeff).
int unique_argmax(const Eigen::Ref<const Eigen::VectorXd>& values);

// Adaptation: the number of ticks from the switch until the choice is `label` and stays so up to
// the end of the period, i.e. (first i such that choice[i..end) == label) - begin + 1. `choice`
// comes from unique_argmax: -1 on a tick where the largest probability is shared.
long adaptation_ticks(const Eigen::Ref<const Eigen::VectorXi>& choice, long begin, long end, int label);
// Ticks until probability[i] >= level for the first time within the period (+1, as above).
long ticks_to_reach(const Eigen::Ref<const Eigen::VectorXd>& probability, long begin, long end, double level);
// Settling: ticks until the last datum of `label` that was kept within the period (+1).
long settle_ticks(const Eigen::Ref<const Eigen::Array<bool, Eigen::Dynamic, 1>>& kept,
                  const Eigen::Ref<const Eigen::VectorXi>& taught, long begin, long end, int label);
// Policy adaptation, on the informative ticks only: those where the new policy (intended) and the
// previous one (alternative) want different behaviors, so the robot's choice (predicted) shows
// which one it follows. Adapted from the first informative tick of a trailing window of `window`
// informative ticks in which predicted == intended at least `level` of the time, every such window
// after it agreeing too. Returns (that tick - begin + 1), or -1 (no informative tick, or never).
long policy_adaptation_ticks(const Eigen::Ref<const Eigen::VectorXi>& predicted,
                             const Eigen::Ref<const Eigen::VectorXi>& intended,
                             const Eigen::Ref<const Eigen::VectorXi>& alternative, long begin, long end,
                             long window = 20, double level = 0.95);
// Rapidness: the time between the user's changes over the adaptation time (infinite adaptation
// time gives 0: no adaptation at all).
double rapidness(double switch_interval, double adaptation_time);

}  // namespace rapidadapt
