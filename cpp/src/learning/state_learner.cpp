#include "rapidadapt/learning/state_learner.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "learning/rule_json.hpp"
#include "learning/store_json.hpp"
#include "rapidadapt/learning/confidence.hpp"
#include "rapidadapt/learning/estimator.hpp"

namespace rapidadapt {
namespace {

constexpr std::size_t kChangeHistory = 64;

std::vector<int> checked_states(std::vector<int> states) {
  if (states.empty()) throw std::invalid_argument("sensor_states is empty: the state learner needs at least one sensor");
  long double product = 1;
  for (std::size_t i = 0; i < states.size(); ++i) {
    if (states[i] < 2) {
      throw std::invalid_argument("sensor_states[" + std::to_string(i) + "] = " + std::to_string(states[i]) +
                                  " is not allowed: every sensor needs at least 2 states");
    }
    product *= states[i];
  }
  if (product >= static_cast<long double>(std::int64_t{1} << 62)) {
    throw std::invalid_argument("sensor_states: the product of all sensors' states (" + std::to_string(static_cast<double>(product)) +
                                ") does not fit a 62-bit state key");
  }
  return states;
}

std::size_t hash_key(std::int64_t key) {
  std::uint64_t x = static_cast<std::uint64_t>(key);
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  return static_cast<std::size_t>(x);
}

}  // namespace

void StateLearnerConfig::validate() const {
  if (capacity < 1) throw std::invalid_argument("StateLearner capacity = " + std::to_string(capacity) + " must be >= 1");
  if (capacity > (1 << 24)) throw std::invalid_argument("StateLearner capacity = " + std::to_string(capacity) + " must be <= 16777216");
  if (change_states < 1) throw std::invalid_argument("StateLearner change_states = " + std::to_string(change_states) + " must be >= 1");
  if (change_window < 1) throw std::invalid_argument("StateLearner change_window = " + std::to_string(change_window) + " must be >= 1");
}

StateLearner::StateLearner(int m, std::vector<int> sensor_states, KeepingRule rule, StateLearnerConfig config)
    : sensor_states_(checked_states(std::move(sensor_states))), config_(config), prior_store_(m, rule), prior_(m) {
  config_.validate();
  const std::size_t n = sensor_states_.size();
  radix_.assign(n, 1);
  for (std::size_t i = n - 1; i-- > 0;) radix_[i] = radix_[i + 1] * sensor_states_[i + 1];
  const auto cap = static_cast<std::size_t>(config_.capacity);
  keys_.assign(cap, -1);
  stores_.assign(cap, EvidenceStore(m, rule));
  labels_.assign(cap, -1);
  newest_.assign(cap, -1);
  epochs_.assign(cap, 0);
  last_.assign(cap, 0);
  slot_states_.assign(cap * n, 0);
  std::size_t size = 2;
  while (size < 2 * cap) size *= 2;
  table_keys_.assign(size, -1);
  table_slots_.assign(size, kEmpty);
  mask_ = size - 1;
  ring_keys_.assign(static_cast<std::size_t>(config_.change_states), -1);
  ring_ticks_.assign(static_cast<std::size_t>(config_.change_states), 0);
  changes_.assign(kChangeHistory, 0);
  votes_ = Eigen::VectorXd::Zero(m);
  belief_ = Eigen::VectorXd::Zero(m);
  verdict_.sensors.resize(n);
  estimate_distribution(prior_store_.counts(), estimator_of(rule), prior_);
}

std::int64_t StateLearner::key_unchecked(const int* states) const {
  std::int64_t k = 0;
  for (std::size_t i = 0; i < sensor_states_.size(); ++i) k += states[i] * radix_[i];
  return k;
}

std::int64_t StateLearner::key(const int* states) const {
  check_states(states);
  return key_unchecked(states);
}

void StateLearner::decode(std::int64_t key, int* out) const {
  for (std::size_t i = 0; i < sensor_states_.size(); ++i) {
    out[i] = static_cast<int>(key / radix_[i]);
    key %= radix_[i];
  }
}

int StateLearner::find(std::int64_t key) const {
  for (std::size_t h = hash_key(key) & mask_;; h = (h + 1) & mask_) {
    if (table_slots_[h] == kEmpty) return -1;
    if (table_keys_[h] == key) return table_slots_[h];
  }
}

void StateLearner::table_insert(std::int64_t key, int slot) {
  std::size_t h = hash_key(key) & mask_;
  while (table_slots_[h] != kEmpty) h = (h + 1) & mask_;
  table_keys_[h] = key;
  table_slots_[h] = slot;
}

void StateLearner::table_erase(std::int64_t key) {
  std::size_t h = hash_key(key) & mask_;
  while (table_keys_[h] != key || table_slots_[h] == kEmpty) {
    if (table_slots_[h] == kEmpty) return;
    h = (h + 1) & mask_;
  }
  // Backward-shift deletion keeps every probe sequence unbroken without tombstones.
  std::size_t hole = h;
  for (std::size_t j = (hole + 1) & mask_; table_slots_[j] != kEmpty; j = (j + 1) & mask_) {
    const std::size_t home = hash_key(table_keys_[j]) & mask_;
    // Move entry j into the hole unless its home lies cyclically in (hole, j].
    const bool stays = hole <= j ? (hole < home && home <= j) : (hole < home || home <= j);
    if (!stays) {
      table_keys_[hole] = table_keys_[j];
      table_slots_[hole] = table_slots_[j];
      hole = j;
    }
  }
  table_keys_[hole] = -1;
  table_slots_[hole] = kEmpty;
}

int StateLearner::take_slot(std::int64_t key) {
  int slot;
  if (used_ < config_.capacity) {
    slot = used_++;
  } else {  // evict: the least recently visited stale slot, else the least recently visited slot
    slot = 0;
    for (int s = 1; s < used_; ++s) {
      const bool fresh_s = epochs_[s] == epoch_, fresh_best = epochs_[slot] == epoch_;
      if (fresh_s < fresh_best || (fresh_s == fresh_best && last_[s] < last_[slot])) slot = s;
    }
    table_erase(keys_[slot]);
    stored_ -= stores_[slot].total();
    stores_[slot].clear();
  }
  keys_[slot] = key;
  labels_[slot] = -1;
  newest_[slot] = -1;
  epochs_[slot] = epoch_;
  decode(key, &slot_states_[static_cast<std::size_t>(slot) * sensor_states_.size()]);
  table_insert(key, slot);
  return slot;
}

int StateLearner::compute_label(int slot) const {
  const EvidenceStore& store = stores_[slot];
  const Eigen::VectorXd& c = store.counts();
  if (!(c.sum() > 0.0)) return -1;
  const double top = c.maxCoeff();
  int tied = 0, first = -1;
  for (int b = 0; b < c.size(); ++b) {
    if (c[b] == top) {
      ++tied;
      if (first < 0) first = b;
    }
  }
  if (tied == 1) return first;
  const std::vector<Datum>& data = store.data();
  for (auto it = data.rbegin(); it != data.rend(); ++it) {
    if (c[it->behavior] == top) return it->behavior;
  }
  return newest_[slot] >= 0 && c[newest_[slot]] == top ? newest_[slot] : first;
}

const LearnerVerdict& StateLearner::observe(const int* states, int b) {
  check_states(states);
  check_behavior_index(b, behaviors());
  ++tick_;
  verdict_.prior = prior_store_.offer(b);
  estimate_distribution(prior_store_.counts(), estimator_of(rule()), prior_);

  const std::int64_t k = key_unchecked(states);
  int slot = find(k);
  if (slot < 0) slot = take_slot(k);
  last_[slot] = tick_;
  const bool fresh = epochs_[slot] == epoch_;
  const int before = labels_[slot];
  EvidenceStore& store = stores_[slot];
  const double total_before = store.total();
  const Verdict v = store.offer(b);
  stored_ += store.total() - total_before;
  newest_[slot] = b;
  for (Verdict& s : verdict_.sensors) s = v;
  labels_[slot] = compute_label(slot);
  epochs_[slot] = epoch_;  // a stale state taught again is fresh

  const bool contradiction = fresh && v.kept && before >= 0 && before != b && store.total() >= 2.0;
  if (contradiction) {
    const int n = config_.change_states;
    int at = -1;
    for (int r = 0; r < ring_size_; ++r)
      if (ring_keys_[r] == k) at = r;
    if (at < 0) {
      if (ring_size_ < n) {
        at = ring_size_++;
      } else {  // replace the oldest
        at = 0;
        for (int r = 1; r < ring_size_; ++r)
          if (ring_ticks_[r] < ring_ticks_[at]) at = r;
      }
    }
    ring_keys_[at] = k;
    ring_ticks_[at] = tick_;
    if (ring_size_ == n) {
      bool recent = true;
      for (int r = 0; r < n; ++r) recent = recent && tick_ - ring_ticks_[r] < config_.change_window;
      if (recent) declare_change();
    }
  }
  return verdict_;
}

void StateLearner::declare_change() {
  ++epoch_;
  changes_[static_cast<std::size_t>(change_count_) % kChangeHistory] = tick_;
  ++change_count_;
  for (int s = 0; s < used_; ++s) {
    // Discount the old policy everywhere: each store keeps its newest datum only.
    EvidenceStore& store = stores_[s];
    if (newest_[s] >= 0) {
      store.clear();
      store.offer(newest_[s]);
    }
    labels_[s] = compute_label(s);
  }
  for (int r = 0; r < ring_size_; ++r) {
    const int s = find(ring_keys_[r]);
    if (s >= 0) epochs_[s] = epoch_;  // contradicted: its newest datum is the new policy's
  }
  ring_size_ = 0;
  recount_stored();
}

void StateLearner::recount_stored() {
  double total = 0.0;
  for (int s = 0; s < used_; ++s) total += stores_[s].total();
  stored_ = total;
}

void StateLearner::store_belief(int slot, double* out) const {
  Eigen::Map<Eigen::VectorXd> o(out, behaviors());
  estimate_distribution(stores_[slot].counts(), estimator_of(rule()), o);
}

void StateLearner::generalize(const int* states, double* out, bool& any) const {
  const std::size_t n = sensor_states_.size();
  int best = std::numeric_limits<int>::max();
  votes_.setZero();
  for (int s = 0; s < used_; ++s) {
    if (epochs_[s] != epoch_ || labels_[s] < 0) continue;
    const int* st = &slot_states_[static_cast<std::size_t>(s) * n];
    int d = 0;
    for (std::size_t i = 0; i < n && d <= best; ++i) d += std::abs(st[i] - states[i]);
    if (d > best) continue;
    if (d < best) {
      best = d;
      votes_.setZero();
    }
    votes_[labels_[s]] += 1.0;
  }
  any = best != std::numeric_limits<int>::max();
  if (!any) return;
  const double total = votes_.sum();
  const double m = static_cast<double>(behaviors());
  for (int b = 0; b < behaviors(); ++b) out[b] = (1.0 + votes_[b]) / (m + total);
}

void StateLearner::posterior(const int* states, double* out) const {
  check_states(states);
  const int slot = find(key_unchecked(states));
  if (slot >= 0 && epochs_[slot] == epoch_ && labels_[slot] >= 0) return store_belief(slot, out);
  bool any = false;
  generalize(states, out, any);
  if (any) return;
  if (slot >= 0 && labels_[slot] >= 0) return store_belief(slot, out);
  for (int b = 0; b < behaviors(); ++b) out[b] = 1.0 / behaviors();
}

int StateLearner::act(const int* states) const {
  posterior(states, belief_.data());
  int best = 0;
  for (int b = 1; b < behaviors(); ++b)
    if (belief_[b] > belief_[best]) best = b;
  return best;
}

int StateLearner::fresh_states() const {
  int n = 0;
  for (int s = 0; s < used_; ++s) n += epochs_[s] == epoch_;
  return n;
}

std::vector<std::int64_t> StateLearner::changes() const {
  std::vector<std::int64_t> out;
  const std::int64_t n = std::min<std::int64_t>(change_count_, kChangeHistory);
  for (std::int64_t c = change_count_ - n; c < change_count_; ++c) out.push_back(changes_[static_cast<std::size_t>(c) % kChangeHistory]);
  return out;
}

int StateLearner::label(const int* states) const {
  const int slot = find(key(states));
  return slot < 0 ? -1 : labels_[slot];
}

bool StateLearner::is_fresh(const int* states) const {
  const int slot = find(key(states));
  return slot >= 0 && epochs_[slot] == epoch_;
}

int StateLearner::source(const int* states) const {
  const int slot = find(key(states));
  if (slot >= 0 && epochs_[slot] == epoch_ && labels_[slot] >= 0) return 0;
  for (int s = 0; s < used_; ++s)
    if (epochs_[s] == epoch_ && labels_[s] >= 0) return 1;
  if (slot >= 0 && labels_[slot] >= 0) return 2;
  return 3;
}

std::string StateLearner::checkpoint_payload() const {
  using nlohmann::json;
  json slots = json::array();
  for (int s = 0; s < used_; ++s) {
    slots.push_back({{"key", keys_[s]}, {"epoch", epochs_[s]}, {"last", last_[s]}, {"newest", newest_[s]},
                     {"store", store_to_json(stores_[s])}});
  }
  json ring = json::array();
  for (int r = 0; r < ring_size_; ++r) ring.push_back({ring_keys_[r], ring_ticks_[r]});
  const json payload = {{"behaviors", behaviors()},
                        {"sensor_states", sensor_states_},
                        {"rule", rule_to_json(rule())},
                        {"capacity", config_.capacity},
                        {"change_states", config_.change_states},
                        {"change_window", config_.change_window},
                        {"prior_store", store_to_json(prior_store_)},
                        {"epoch", epoch_},
                        {"tick", tick_},
                        {"changes", changes()},
                        {"change_count", change_count_},
                        {"ring", ring},
                        {"slots", slots}};
  return payload.dump();
}

StateLearner StateLearner::from_checkpoint_payload(const std::string& payload) {
  using nlohmann::json;
  const json j = json::parse(payload);
  check_keys(j, {"behaviors", "sensor_states", "rule", "capacity", "change_states", "change_window", "prior_store", "epoch",
                 "tick", "changes", "change_count", "ring", "slots"},
             "StateLearner checkpoint");
  StateLearnerConfig config;
  config.capacity = j.at("capacity").get<int>();
  config.change_states = j.at("change_states").get<int>();
  config.change_window = j.at("change_window").get<int>();
  StateLearner l(j.at("behaviors").get<int>(), j.at("sensor_states").get<std::vector<int>>(), rule_from_json(j.at("rule")), config);
  restore_store(l.prior_store_, j.at("prior_store"));
  estimate_distribution(l.prior_store_.counts(), estimator_of(l.rule()), l.prior_);
  l.epoch_ = j.at("epoch").get<std::uint32_t>();
  l.tick_ = j.at("tick").get<std::int64_t>();
  if (l.tick_ < 0) throw std::invalid_argument("StateLearner checkpoint: tick must be >= 0");
  const json& slots = j.at("slots");
  if (slots.size() > static_cast<std::size_t>(config.capacity)) {
    throw std::invalid_argument("StateLearner checkpoint: " + std::to_string(slots.size()) + " slots exceed the capacity " +
                                std::to_string(config.capacity));
  }
  std::int64_t states_total = 1;
  for (int c : l.sensor_states_) states_total *= c;
  for (const json& s : slots) {
    const std::int64_t key = s.at("key").get<std::int64_t>();
    if (key < 0 || key >= states_total) throw std::invalid_argument("StateLearner checkpoint: a slot key is out of range");
    if (l.find(key) >= 0) throw std::invalid_argument("StateLearner checkpoint: a state appears in two slots");
    const int slot = l.take_slot(key);
    l.epochs_[slot] = s.at("epoch").get<std::uint32_t>();
    if (l.epochs_[slot] > l.epoch_) throw std::invalid_argument("StateLearner checkpoint: a slot's epoch is ahead of the learner's");
    l.last_[slot] = s.at("last").get<std::int64_t>();
    l.newest_[slot] = s.at("newest").get<int>();
    if (l.newest_[slot] < -1 || l.newest_[slot] >= l.behaviors())
      throw std::invalid_argument("StateLearner checkpoint: a slot's newest behavior is out of range");
    restore_store(l.stores_[slot], s.at("store"));
    l.labels_[slot] = l.compute_label(slot);
  }
  const json& ring = j.at("ring");
  if (ring.size() > static_cast<std::size_t>(config.change_states))
    throw std::invalid_argument("StateLearner checkpoint: the contradiction ring is longer than change_states");
  for (const json& r : ring) {
    l.ring_keys_[l.ring_size_] = r.at(0).get<std::int64_t>();
    l.ring_ticks_[l.ring_size_] = r.at(1).get<std::int64_t>();
    ++l.ring_size_;
  }
  const std::vector<std::int64_t> changes = j.at("changes").get<std::vector<std::int64_t>>();
  l.change_count_ = j.at("change_count").get<std::int64_t>();
  if (l.change_count_ < static_cast<std::int64_t>(changes.size()))
    throw std::invalid_argument("StateLearner checkpoint: change_count is below the changes listed");
  for (std::size_t c = 0; c < changes.size(); ++c) {
    const std::int64_t index = l.change_count_ - static_cast<std::int64_t>(changes.size()) + static_cast<std::int64_t>(c);
    l.changes_[static_cast<std::size_t>(index) % kChangeHistory] = changes[c];
  }
  l.recount_stored();
  return l;
}

}  // namespace rapidadapt
