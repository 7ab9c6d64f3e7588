#pragma once
// The control loop's log: one row per tick, columns as arrays, in a ring buffer preallocated
// for `capacity` rows. record() never allocates and never does I/O; when the ring is full the
// oldest row is overwritten and counted in dropped(). Whoever owns the loop drains it between
// ticks (to CSV, to numpy) and clears it.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rapidadapt/world/geometry.hpp"

namespace rapidadapt {

struct TickLog {
  using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using RowMatrixXi = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using RowMatrixXb = Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  TickLog() = default;
  TickLog(std::size_t capacity, int sensors, int behaviors);

  std::size_t capacity() const { return static_cast<std::size_t>(time.size()); }
  std::size_t size() const { return size_; }
  std::int64_t dropped() const { return dropped_; }
  // Storage row of the k-th oldest logged tick, 0 <= k < size().
  Eigen::Index row(std::size_t k) const { return static_cast<Eigen::Index>((start_ + k) % capacity()); }
  // Storage row for the next tick (overwriting the oldest when full).
  Eigen::Index next_row();
  void clear() { start_ = size_ = 0; }

  // Columns (storage order; read them through row(k)).
  Eigen::VectorXd time;                  // s, at the start of the tick
  RowMatrixXd pose;                      // x, y, theta at the start of the tick
  RowMatrixXd ranges;                    // what the tick sensed
  RowMatrixXi states;                    // the discretized ranges
  Eigen::VectorXi command;               // the teacher's behavior, -1 when not commanding
  Eigen::VectorXi demonstrated;          // the datum the learner was given, -1 when none
  Eigen::VectorXi intended;              // what the teacher's policy wants, teaching or not (-1: none)
  Eigen::VectorXi alternative;           // what the previous policy would want here (-1: none)
  Eigen::Array<bool, Eigen::Dynamic, 1> teaching;  // demonstrated >= 0
  Eigen::Array<bool, Eigen::Dynamic, 1> prior_kept;
  Eigen::VectorXd prior_change;          // E of the prior store (NaN when not teaching)
  RowMatrixXb kept;                      // per sensor (false for a preference learner)
  RowMatrixXd change;                    // per sensor E (NaN when not evaluated)
  RowMatrixXd prior;                     // P(B) after the tick's learning
  RowMatrixXd belief;                    // Bel(B | states) after the tick's learning
  Eigen::VectorXi predicted;             // the learner's choice for these states before this tick's datum
  Eigen::VectorXi action;                // the behavior the robot executed
  Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1> collisions;  // cumulative contacts after the tick
  // Asking (design.md §4.12), filled when the loop has an ask rule (`asking`); the CSV then ends
  // with the columns asked, ask_reason (0 none, 1 unfamiliar, 2 ambiguous, 3 contradicted).
  bool asking = false;
  Eigen::Array<bool, Eigen::Dynamic, 1> asked;
  Eigen::VectorXi ask_reason;

  // The CSV header and one row (k-th oldest), for the executable's log file.
  std::string csv_header() const;
  void append_csv_row(std::size_t k, std::string& out) const;

 private:
  std::size_t start_ = 0, size_ = 0;
  std::int64_t dropped_ = 0;
};

}  // namespace rapidadapt
