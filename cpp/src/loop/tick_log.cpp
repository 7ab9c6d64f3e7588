#include "rapidadapt/loop/tick_log.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace rapidadapt {

TickLog::TickLog(std::size_t capacity, int sensors, int behaviors) {
  if (capacity == 0) throw std::invalid_argument("a tick log needs a capacity of at least 1 row");
  const auto n = static_cast<Eigen::Index>(capacity);
  time.resize(n);
  pose.resize(n, 3);
  ranges.resize(n, sensors);
  states.resize(n, sensors);
  command.resize(n);
  demonstrated.resize(n);
  intended.resize(n);
  alternative.resize(n);
  teaching.resize(n);
  prior_kept.resize(n);
  prior_change.resize(n);
  kept.resize(n, sensors);
  change.resize(n, sensors);
  prior.resize(n, behaviors);
  belief.resize(n, behaviors);
  predicted.resize(n);
  action.resize(n);
  collisions.resize(n);
  asked.resize(n);
  ask_reason.resize(n);
}

Eigen::Index TickLog::next_row() {
  if (size_ == capacity()) {
    const auto r = static_cast<Eigen::Index>(start_);
    start_ = (start_ + 1) % capacity();
    ++dropped_;
    return r;
  }
  return static_cast<Eigen::Index>((start_ + size_++) % capacity());
}

std::string TickLog::csv_header() const {
  std::string h = "time,x,y,theta";
  for (Eigen::Index i = 0; i < ranges.cols(); ++i) h += ",range" + std::to_string(i);
  for (Eigen::Index i = 0; i < states.cols(); ++i) h += ",state" + std::to_string(i);
  h += ",command,demonstrated,intended,alternative,teaching,prior_kept,prior_change";
  for (Eigen::Index i = 0; i < kept.cols(); ++i) h += ",kept" + std::to_string(i);
  for (Eigen::Index i = 0; i < change.cols(); ++i) h += ",change" + std::to_string(i);
  for (Eigen::Index b = 0; b < prior.cols(); ++b) h += ",prior" + std::to_string(b);
  for (Eigen::Index b = 0; b < belief.cols(); ++b) h += ",belief" + std::to_string(b);
  return h + ",predicted,action,collisions" + (asking ? ",asked,ask_reason\n" : "\n");
}

namespace {
void put(std::string& out, double v) {
  char buffer[32];
  const int n = std::isnan(v) ? std::snprintf(buffer, sizeof buffer, "nan") : std::snprintf(buffer, sizeof buffer, "%.17g", v);
  out.append(buffer, static_cast<std::size_t>(n));
}
void put(std::string& out, long long v) { out += std::to_string(v); }
}  // namespace

void TickLog::append_csv_row(std::size_t k, std::string& out) const {
  const Eigen::Index r = row(k);
  put(out, time[r]);
  for (Eigen::Index c = 0; c < 3; ++c) out += ',', put(out, pose(r, c));
  for (Eigen::Index c = 0; c < ranges.cols(); ++c) out += ',', put(out, ranges(r, c));
  for (Eigen::Index c = 0; c < states.cols(); ++c) out += ',', put(out, static_cast<long long>(states(r, c)));
  out += ',', put(out, static_cast<long long>(command[r]));
  out += ',', put(out, static_cast<long long>(demonstrated[r]));
  out += ',', put(out, static_cast<long long>(intended[r]));
  out += ',', put(out, static_cast<long long>(alternative[r]));
  out += ',', put(out, static_cast<long long>(teaching[r]));
  out += ',', put(out, static_cast<long long>(prior_kept[r]));
  out += ',', put(out, prior_change[r]);
  for (Eigen::Index c = 0; c < kept.cols(); ++c) out += ',', put(out, static_cast<long long>(kept(r, c)));
  for (Eigen::Index c = 0; c < change.cols(); ++c) out += ',', put(out, change(r, c));
  for (Eigen::Index c = 0; c < prior.cols(); ++c) out += ',', put(out, prior(r, c));
  for (Eigen::Index c = 0; c < belief.cols(); ++c) out += ',', put(out, belief(r, c));
  out += ',', put(out, static_cast<long long>(predicted[r]));
  out += ',', put(out, static_cast<long long>(action[r]));
  out += ',', put(out, static_cast<long long>(collisions[r]));
  if (asking) {
    out += ',', put(out, static_cast<long long>(asked[r]));
    out += ',', put(out, static_cast<long long>(ask_reason[r]));
  }
  out += '\n';
}

}  // namespace rapidadapt
