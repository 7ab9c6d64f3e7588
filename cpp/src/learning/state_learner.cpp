#include "rapidadapt/learning/state_learner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "learning/rule_json.hpp"
#include "learning/store_json.hpp"
#include "rapidadapt/learning/confidence.hpp"
#include "rapidadapt/learning/ask.hpp"
#include "rapidadapt/learning/estimator.hpp"

namespace rapidadapt {
namespace {

constexpr std::size_t kChangeHistory = 64;
constexpr int kMaxModes = 64;
// Expert scores forget with this factor per first visit (about the last 10 count).
constexpr double kScoreDecay = 0.9;

// The index of the largest of v[0..m), the lowest on ties (act()'s rule).
int argmax(const double* v, int m) {
  int best = 0;
  for (int j = 1; j < m; ++j)
    if (v[j] > v[best]) best = j;
  return best;
}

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
  if (change_window > (1 << 24))
    throw std::invalid_argument("StateLearner change_window = " + std::to_string(change_window) + " must be <= 16777216");
  if (modes < 1 || modes > kMaxModes)
    throw std::invalid_argument("StateLearner modes = " + std::to_string(modes) + " must be in [1, " + std::to_string(kMaxModes) + "]");
  if (static_cast<long long>(capacity) * modes > (1LL << 26))
    throw std::invalid_argument("StateLearner capacity x modes = " + std::to_string(static_cast<long long>(capacity) * modes) +
                                " must be <= 67108864");
  if (recall_states < 1) throw std::invalid_argument("StateLearner recall_states = " + std::to_string(recall_states) + " must be >= 1");
  if (merge_states < 1) throw std::invalid_argument("StateLearner merge_states = " + std::to_string(merge_states) + " must be >= 1");
  if (distance != StateDistance::levels && distance != StateDistance::vdm)
    throw std::invalid_argument("StateLearner distance = " + std::to_string(static_cast<int>(distance)) + " is unknown: allowed are levels, vdm");
  if (!(temperature >= 0.0 && temperature <= 1e6))
    throw std::invalid_argument("StateLearner temperature = " + std::to_string(temperature) + " must be in [0, 1e6]");
  if (generalizer != StateGeneralizer::nearest && generalizer != StateGeneralizer::tree)
    throw std::invalid_argument("StateLearner generalizer = " + std::to_string(static_cast<int>(generalizer)) +
                                " is unknown: allowed are nearest, tree");
  if (generalizer == StateGeneralizer::tree && (distance != StateDistance::levels || temperature != 0.0))
    throw std::invalid_argument("StateLearner generalizer 'tree' has no distance or temperature (they are the nearest "
                                "expert's): leave distance at 'levels' and temperature at 0");
  for (std::size_t b = 0; b < mirror.size(); ++b) {
    const int to = mirror[b];
    if (to < 0 || to >= static_cast<int>(mirror.size()) || mirror[static_cast<std::size_t>(to)] != static_cast<int>(b))
      throw std::invalid_argument("StateLearner mirror[" + std::to_string(b) + "] = " + std::to_string(to) +
                                  ": mirror must be a permutation of the behaviors 0..m-1 that is its own inverse "
                                  "(e.g. forward, left, right -> [0, 2, 1]), or empty for none");
  }
}

const char* distance_name(StateDistance d) { return d == StateDistance::vdm ? "vdm" : "levels"; }

StateDistance distance_from_name(const std::string& name) {
  if (name == "levels") return StateDistance::levels;
  if (name == "vdm") return StateDistance::vdm;
  throw std::invalid_argument("state learner distance '" + name + "' is unknown: allowed are 'levels', 'vdm'");
}

const char* generalizer_name(StateGeneralizer g) { return g == StateGeneralizer::tree ? "tree" : "nearest"; }

StateGeneralizer generalizer_from_name(const std::string& name) {
  if (name == "nearest") return StateGeneralizer::nearest;
  if (name == "tree") return StateGeneralizer::tree;
  throw std::invalid_argument("state learner generalizer '" + name + "' is unknown: allowed are 'nearest', 'tree'");
}

StateLearner::StateLearner(int m, std::vector<int> sensor_states, KeepingRule rule, StateLearnerConfig config)
    : sensor_states_(checked_states(std::move(sensor_states))), config_(config), prior_store_(m, rule), prior_(m) {
  config_.validate();
  const std::size_t n = sensor_states_.size();
  if (!config_.mirror.empty()) {
    if (static_cast<int>(config_.mirror.size()) != m)
      throw std::invalid_argument("StateLearner mirror has " + std::to_string(config_.mirror.size()) + " entries: it needs one per behavior (" +
                                  std::to_string(m) + "), or none");
    for (std::size_t i = 0; i < n; ++i) {
      if (sensor_states_[i] != sensor_states_[n - 1 - i])
        throw std::invalid_argument("StateLearner mirror: sensor " + std::to_string(i) + " has " + std::to_string(sensor_states_[i]) +
                                    " states and its mirror image, sensor " + std::to_string(n - 1 - i) + ", has " +
                                    std::to_string(sensor_states_[n - 1 - i]) + ": a mirrored state needs both alike");
    }
  }
  radix_.assign(n, 1);
  for (std::size_t i = n - 1; i-- > 0;) radix_[i] = radix_[i + 1] * sensor_states_[i + 1];
  const auto cap = static_cast<std::size_t>(config_.capacity);
  const auto cells = cap * static_cast<std::size_t>(config_.modes);
  keys_.assign(cap, -1);
  last_.assign(cap, 0);
  slot_states_.assign(cap * n, 0);
  stores_.assign(cells, EvidenceStore(m, rule));
  labels_.assign(cells, -1);
  newest_.assign(cells, -1);
  born_.assign(cells, -1);
  mode_used_.assign(static_cast<std::size_t>(config_.modes), 0);
  mode_used_[0] = 1;
  mode_active_.assign(static_cast<std::size_t>(config_.modes), 0);
  mode_left_.assign(static_cast<std::size_t>(config_.modes), -1);
  scores_.assign(2 * static_cast<std::size_t>(config_.modes), 1.0);
  std::size_t size = 2;
  while (size < 2 * cap) size *= 2;
  table_keys_.assign(size, -1);
  table_slots_.assign(size, kEmpty);
  mask_ = size - 1;
  ring_keys_.assign(static_cast<std::size_t>(config_.change_states), -1);
  ring_ticks_.assign(static_cast<std::size_t>(config_.change_states), 0);
  const auto window = static_cast<std::size_t>(config_.change_window);
  surprise_keys_.assign(window, -1);
  surprise_ticks_.assign(window, 0);
  surprise_behaviors_.assign(window, -1);
  hint_keys_.assign(window, -1);
  hint_ticks_.assign(window, 0);
  hint_modes_.assign(window, -1);
  hint_surprise_.assign(window, 0);
  changes_.assign(kChangeHistory, 0);
  change_modes_.assign(kChangeHistory, 0);
  votes_ = Eigen::VectorXd::Zero(m);
  votes_prev_ = Eigen::VectorXd::Zero(m);
  scratch_ = Eigen::VectorXd::Zero(m);
  map_ = Eigen::MatrixXd::Zero(m, m);
  belief_ = Eigen::VectorXd::Zero(m);
  state_offset_.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) state_offset_[i + 1] = state_offset_[i] + sensor_states_[i];
  const auto levels = static_cast<std::size_t>(state_offset_[n]);
  for (int q = 0; q < 2; ++q) {
    level_counts_[q].assign(config_.distance == StateDistance::vdm ? levels * static_cast<std::size_t>(m) : 0, 0.0);
    level_distance_[q].assign(levels, 0.0);
    slot_distance_[q].assign(cap, 0.0);
    mirror_distance_[q].assign(config_.mirror.empty() ? 0 : cap, 0.0);
  }
  if (config_.generalizer == StateGeneralizer::tree) {
    const std::size_t samples = 2 * cap;  // every labelled state and its mirror image
    for (int q = 0; q < 2; ++q) {
      tree_cells_[q].assign(samples * n, 0);
      tree_labels_[q].assign(samples, 0);
      tree_index_[q].assign(samples, 0);
      tree_nodes_[q].assign(2 * samples, TreeNode{});  // a tree with pure leaves over distinct samples: < 2 samples nodes
      tree_counts_[q].assign(2 * samples * static_cast<std::size_t>(m), 0.0);
    }
    tree_histogram_.assign(levels * static_cast<std::size_t>(m), 0);
  }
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
  } else {  // evict: the least recently visited slot the current mode has no label for, else the least recent
    slot = 0;
    for (int s = 1; s < used_; ++s) {
      const bool known_s = labels_[at(s, current_)] >= 0, known_best = labels_[at(slot, current_)] >= 0;
      if (known_s < known_best || (known_s == known_best && last_[s] < last_[slot])) slot = s;
    }
    table_erase(keys_[slot]);
    for (int q = 0; q < config_.modes; ++q) {
      stored_ -= stores_[at(slot, q)].total();
      stores_[at(slot, q)].clear();
      labels_[at(slot, q)] = -1;
      newest_[at(slot, q)] = -1;
      born_[at(slot, q)] = -1;
    }
    ++labels_version_;
  }
  keys_[slot] = key;
  decode(key, &slot_states_[static_cast<std::size_t>(slot) * sensor_states_.size()]);
  table_insert(key, slot);
  return slot;
}

int StateLearner::compute_label(std::size_t cell) const {
  const EvidenceStore& store = stores_[cell];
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
  return newest_[cell] >= 0 && c[newest_[cell]] == top ? newest_[cell] : first;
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

  // The answer the robot would have given, and the experts' (scored on the mode's first visits).
  int nearest = -1, mapped = -1;
  answer(states, slot, belief_.data(), nearest, mapped);
  const int predicted = argmax(belief_.data(), behaviors());
  const std::size_t cell = at(slot, current_);
  const int before = labels_[cell];
  if (before < 0 && nearest >= 0 && mapped >= 0) {
    double* score = &scores_[2 * static_cast<std::size_t>(current_)];
    score[0] = kScoreDecay * score[0] + (nearest == b ? 1.0 : 0.0);
    score[1] = kScoreDecay * score[1] + (mapped == b ? 1.0 : 0.0);
  }
  if (predicted != b) note_surprise(k, b);

  const std::int64_t left_at = mode_left_[current_];
  if (before >= 0 && before != b && left_at >= 0 && born_[cell] <= left_at && left_at - born_[cell] < config_.change_window) {
    // The cell was born in the last change_window observations before this mode was left: in
    // the lag between the user's change and its detection, so it most likely holds the policy
    // the mode was left for. Contradicting it is no evidence of a change: drop it and learn.
    stored_ -= stores_[cell].total();
    stores_[cell].clear();
    labels_[cell] = newest_[cell] = -1;
    born_[cell] = -1;
    ++labels_version_;
  } else if (before >= 0 && before != b) {
    if (note_contradiction(k)) declare_change(-1);
  } else if (before < 0) {
    // The most recently active other mode holding exactly b at s. Not the mode a change left
    // within the last change_window observations: that contradiction is newer and stronger
    // evidence than a hint (here the current mode had nothing to say); only a contradiction can
    // undo it.
    const bool just_left = change_count_ > 0 && tick_ - changes_[static_cast<std::size_t>(change_count_ - 1) % kChangeHistory] <
                                                     config_.change_window;
    // The most recently active such mode holding `label` at slot `where` (and, with `empty` >= 0,
    // nothing at slot `empty`).
    auto holding = [&](int where, int label, int empty) {
      int found = -1;
      for (int q = 0; q < config_.modes; ++q) {
        if (q == current_ || !mode_used_[q] || labels_[at(where, q)] != label || (just_left && q == previous_) ||
            (empty >= 0 && labels_[at(empty, q)] >= 0))
          continue;
        if (found < 0 || mode_active_[q] > mode_active_[found]) found = q;
      }
      return found;
    };
    int recalled = holding(slot, b, -1);
    // Failing that, through the mirror: another mode holding b's mirror image at s's image, where
    // the current mode holds neither and that mode has nothing at s itself (the generalizer
    // answers so too, and the user who returns to a policy often meets its situations mirrored).
    const int y = recalled < 0 ? image_slot(states) : -1;
    if (y >= 0 && y != slot && labels_[at(y, current_)] < 0)
      recalled = holding(y, config_.mirror[static_cast<std::size_t>(b)], slot);
    if (recalled >= 0) {
      const int routes = note_recall(k, recalled, predicted != b);
      // Where the answer was wrong, the hint asks for a recall (checked in declare_change);
      // agreement alone only merges a mode that is the same policy as the current one.
      if ((routes & 1) || ((routes & 2) && same_policy(current_, recalled, config_.merge_states))) declare_change(recalled);
    }
  }

  const std::size_t learn = at(slot, current_);
  EvidenceStore& store = stores_[learn];
  const double total_before = store.total();
  if (born_[learn] < 0) born_[learn] = tick_;
  const Verdict v = store.offer(b);
  stored_ += store.total() - total_before;
  newest_[learn] = b;
  const int label = compute_label(learn);
  if (label != labels_[learn]) labels_[learn] = label, ++labels_version_;
  mode_active_[current_] = tick_;
  for (Verdict& s : verdict_.sensors) s = v;
  return verdict_;
}

void StateLearner::note_surprise(std::int64_t key, int b) {
  const auto cap = static_cast<int>(surprise_keys_.size());
  surprise_keys_[surprise_head_] = key;
  surprise_ticks_[surprise_head_] = tick_;
  surprise_behaviors_[surprise_head_] = b;
  surprise_head_ = (surprise_head_ + 1) % cap;
  surprise_size_ = std::min(surprise_size_ + 1, cap);
}

bool StateLearner::note_contradiction(std::int64_t key) {
  const int n = config_.change_states;
  int slot_in_ring = -1;
  for (int r = 0; r < ring_size_; ++r)
    if (ring_keys_[r] == key) slot_in_ring = r;
  if (slot_in_ring < 0) {
    if (ring_size_ < n) {
      slot_in_ring = ring_size_++;
    } else {  // replace the oldest
      slot_in_ring = 0;
      for (int r = 1; r < ring_size_; ++r)
        if (ring_ticks_[r] < ring_ticks_[slot_in_ring]) slot_in_ring = r;
    }
  }
  ring_keys_[slot_in_ring] = key;
  ring_ticks_[slot_in_ring] = tick_;
  if (ring_size_ < n) return false;
  for (int r = 0; r < n; ++r)
    if (tick_ - ring_ticks_[r] >= config_.change_window) return false;
  return true;
}

int StateLearner::note_recall(std::int64_t key, int mode, bool surprise) {
  const auto cap = static_cast<int>(hint_keys_.size());
  hint_keys_[hint_head_] = key;
  hint_ticks_[hint_head_] = tick_;
  hint_modes_[hint_head_] = mode;
  hint_surprise_[hint_head_] = surprise ? 1 : 0;
  hint_head_ = (hint_head_ + 1) % cap;
  hint_size_ = std::min(hint_size_ + 1, cap);
  // Distinct states among this mode's hints within the window (the ring is at most window long):
  // all of them, and those where the answer was wrong.
  int distinct = 0, distinct_surprises = 0;
  for (int i = 0; i < hint_size_; ++i) {
    const int a = (hint_head_ - 1 - i + cap) % cap;
    if (hint_modes_[a] != mode || tick_ - hint_ticks_[a] >= config_.change_window) continue;
    bool seen = false, seen_surprise = false;
    for (int j = 0; j < i; ++j) {
      const int c = (hint_head_ - 1 - j + cap) % cap;
      if (hint_modes_[c] != mode || tick_ - hint_ticks_[c] >= config_.change_window || hint_keys_[c] != hint_keys_[a]) continue;
      seen = true;
      seen_surprise = seen_surprise || hint_surprise_[c];
    }
    distinct += !seen;
    distinct_surprises += hint_surprise_[a] && !seen_surprise;
  }
  return (distinct_surprises >= config_.recall_states ? 1 : 0) | (distinct >= config_.recall_states ? 2 : 0);
}

bool StateLearner::same_policy(int a, int b, int at_least) const {
  // Up to one in ten shared states may disagree: the data of a new policy that reach the old
  // mode before the change is declared (and a teacher's slips) must not split one policy in two.
  // Two policies that differ where it matters disagree far more often.
  // With the mirror, a state labelled in a whose image only b labelled (neither mode labelled the
  // other one) is a shared state too, compared through the mirror: the two periods of one policy
  // often meet the same situations on opposite sides (design.md §4.11).
  const std::size_t n = sensor_states_.size();
  int common = 0, disagree = 0;
  for (int s = 0; s < used_; ++s) {
    const int la = labels_[at(s, a)], lb = labels_[at(s, b)];
    if (la >= 0 && lb >= 0) {
      ++common, disagree += la != lb;
    } else if (la >= 0) {
      const int y = image_slot(&slot_states_[static_cast<std::size_t>(s) * n]);
      if (y < 0 || y == s || labels_[at(y, a)] >= 0 || labels_[at(y, b)] < 0) continue;
      ++common, disagree += config_.mirror[static_cast<std::size_t>(la)] != labels_[at(y, b)];
    }
  }
  return common >= at_least && 10 * disagree <= common;
}

int StateLearner::mode_answer(int mode, int slot, const int* states) const {
  const int label = labels_[at(slot, mode)];
  if (label >= 0) return label;
  if (expert_votes(states, mode, 1, votes_prev_) == std::numeric_limits<double>::infinity()) return -1;
  return argmax(votes_prev_.data(), behaviors());
}

void StateLearner::drop_lag_cells(int recalled, int other) {
  // Cells the recalled mode was taught in the lag before it was last left (the user had already
  // changed policy; the change was not yet declared) most likely hold the policy it was left for.
  // The lag rule of observe() clears such a cell when the user contradicts it; one the user does
  // not visit again would answer with the other policy for good. Here, at the recall, a cell
  // born within 2 x change_window observations before the mode was left goes when `other` (that
  // other policy, with all it learned since) answers as the cell does and the recalled mode's own
  // other data do not (its generalizer without the cell).
  if (mode_left_[recalled] < 0) return;
  const std::int64_t until = mode_left_[recalled], from = until - 2 * static_cast<std::int64_t>(config_.change_window);
  const std::size_t n = sensor_states_.size();
  for (int s = 0; s < used_; ++s) {
    const std::size_t cell = at(s, recalled);
    const int label = labels_[cell];
    if (label < 0 || born_[cell] < from || born_[cell] > until) continue;
    const int* st = &slot_states_[static_cast<std::size_t>(s) * n];
    if (mode_answer(other, s, st) != label) continue;
    labels_[cell] = -1;  // the recalled mode's answer without the cell (scratch set 1 refits)
    ++labels_version_;
    const int without = mode_answer(recalled, s, st);
    labels_[cell] = label;
    ++labels_version_;
    if (without == label || without < 0) continue;  // < 0: the cell was all it knew
    stored_ -= stores_[cell].total();
    stores_[cell].clear();
    labels_[cell] = newest_[cell] = -1;
    born_[cell] = -1;
    ++labels_version_;
  }
}

void StateLearner::declare_change(int hinted) {
  // Score every other mode in use on the recent surprises: where it holds a label, does it say
  // what the user did? A recall hint only stands if its mode is the best of them: a mode that
  // agrees with the user where the policies happen to coincide, and not elsewhere, is no recall.
  int target = hinted >= 0 && same_policy(current_, hinted, config_.merge_states) ? hinted : -1;
  double best = 0.0;
  const auto cap = static_cast<int>(surprise_keys_.size());
  for (int q = 0; q < config_.modes && target < 0; ++q) {
    if (q == current_ || !mode_used_[q]) continue;
    double score = 0.0;
    for (int i = 0; i < surprise_size_; ++i) {
      const int a = (surprise_head_ - 1 - i + cap) % cap;
      if (tick_ - surprise_ticks_[a] >= config_.change_window) continue;
      const int s = find(surprise_keys_[a]);
      // A surprise the current mode has since learned (it now holds that behavior) is no
      // evidence against it.
      if (s < 0 || labels_[at(s, current_)] == surprise_behaviors_[a]) continue;
      const int l = labels_[at(s, q)];
      if (l >= 0) {
        score += l == surprise_behaviors_[a] ? 1.0 : -1.0;
      } else if (config_.recall_by_generalizer) {
        // Scratch set 1 (the previous mode's): refitted for q if needed, exact either way.
        expert_votes(&slot_states_[static_cast<std::size_t>(s) * sensor_states_.size()], q, 1, votes_prev_);
        if (votes_prev_.sum() > 0.0) score += argmax(votes_prev_.data(), behaviors()) == surprise_behaviors_[a] ? 0.5 : -0.5;
      }
    }
    if (score <= 0.0 || (hinted >= 0 && score < config_.recall_states)) continue;
    if (score > best || (score == best && mode_active_[q] > mode_active_[target])) target = q, best = score;
  }
  if (hinted >= 0 && target != hinted) return;
  const int left = current_;
  mode_left_[left] = tick_;
  if (target >= 0) {
    ++recall_count_;
    // A mode that is the same policy as the recalled one was this old policy all along (a change
    // declared too early, before the old policy was recognised): fold what it learned into the
    // old mode, free it, and keep the mode before it as the previous one. Swapping the stores
    // moves their buffers: nothing allocates.
    if (same_policy(left, target, 1)) {
      for (int s = 0; s < used_; ++s) {  // the newer data win where the two disagree
        const std::size_t from = at(s, left), to = at(s, target);
        if (labels_[from] < 0) continue;
        std::swap(stores_[from], stores_[to]);
        labels_[to] = labels_[from];
        ++labels_version_;
        newest_[to] = newest_[from];
        born_[to] = born_[from];
      }
      const int before_left = previous_;
      clear_mode(left);
      mode_used_[left] = 0;
      previous_ = before_left == target ? -1 : before_left;
    } else {  // the mode left is the other policy: what the recalled one was taught in the lag may be its
      drop_lag_cells(target, left);
      previous_ = left;
    }
  } else {  // a new policy: an unused mode, else the least recently active one, cleared
    for (int q = 0; q < config_.modes && target < 0; ++q)
      if (!mode_used_[q]) target = q;
    if (target < 0) {
      for (int q = 0; q < config_.modes; ++q) {
        if (config_.modes > 1 && q == current_) continue;
        if (target < 0 || mode_active_[q] < mode_active_[target]) target = q;
      }
    }
    clear_mode(target);
    previous_ = target == left ? -1 : left;
  }
  current_ = target;
  mode_used_[target] = 1;
  mode_active_[target] = tick_;
  changes_[static_cast<std::size_t>(change_count_) % kChangeHistory] = tick_;
  change_modes_[static_cast<std::size_t>(change_count_) % kChangeHistory] = target;
  ++change_count_;
  ring_size_ = 0;
  surprise_size_ = surprise_head_ = 0;
  hint_size_ = hint_head_ = 0;
}

void StateLearner::clear_mode(int mode) {
  for (int s = 0; s < used_; ++s) {
    const std::size_t cell = at(s, mode);
    stored_ -= stores_[cell].total();
    stores_[cell].clear();
    labels_[cell] = -1;
    newest_[cell] = -1;
    born_[cell] = -1;
    ++labels_version_;
  }
  scores_[2 * static_cast<std::size_t>(mode)] = scores_[2 * static_cast<std::size_t>(mode) + 1] = 1.0;
  mode_left_[mode] = -1;
  if (previous_ == mode) previous_ = -1;
}

void StateLearner::recount_stored() {
  double total = 0.0;
  for (const EvidenceStore& s : stores_) total += s.total();
  stored_ = total;
}

void StateLearner::store_belief(std::size_t cell, double* out) const {
  Eigen::Map<Eigen::VectorXd> o(out, behaviors());
  estimate_distribution(stores_[cell].counts(), estimator_of(rule()), o);
}

double StateLearner::nearest_votes(const int* states, int mode, int q, Eigen::VectorXd& votes) const {
  const std::size_t n = sensor_states_.size();
  const int m = behaviors();
  const std::vector<int>& mirror = config_.mirror;
  const bool mirrored = !mirror.empty();
  double* dist = level_distance_[q].data();  // dist[offset_i + v]: sensor i at v against the query's s_i
  if (config_.distance == StateDistance::vdm) {
    // Label counts per (sensor, state, behavior) of the mode's labelled states (and their mirror
    // images), recounted only when a label changed since they were counted for this mode.
    double* counts = level_counts_[q].data();
    const bool counted = counted_mode_[q] == mode && counted_version_[q] == labels_version_;
    if (!counted) std::fill(level_counts_[q].begin(), level_counts_[q].end(), 0.0);
    counted_mode_[q] = mode;
    counted_version_[q] = labels_version_;
    for (int s = 0; !counted && s < used_; ++s) {
      const int l = labels_[at(s, mode)];
      if (l < 0) continue;
      const int* st = &slot_states_[static_cast<std::size_t>(s) * n];
      for (std::size_t i = 0; i < n; ++i) counts[static_cast<std::size_t>(state_offset_[i] + st[i]) * m + l] += 1.0;
      if (mirrored) {
        for (std::size_t i = 0; i < n; ++i) counts[static_cast<std::size_t>(state_offset_[i] + st[n - 1 - i]) * m + mirror[l]] += 1.0;
      }
    }
    // P(b | sensor i at v) with one pseudo-count per behavior, against the query's level.
    for (std::size_t i = 0; i < n; ++i) {
      const double* at_query = &counts[static_cast<std::size_t>(state_offset_[i] + states[i]) * m];
      double total_query = m;
      for (int b = 0; b < m; ++b) total_query += at_query[b];
      for (int v = 0; v < sensor_states_[i]; ++v) {
        const double* row = &counts[static_cast<std::size_t>(state_offset_[i] + v) * m];
        double total = m;
        for (int b = 0; b < m; ++b) total += row[b];
        double d = 0.0;
        for (int b = 0; b < m; ++b) d += std::abs((1.0 + at_query[b]) / total_query - (1.0 + row[b]) / total);
        dist[state_offset_[i] + v] = d;
      }
    }
  } else {
    for (std::size_t i = 0; i < n; ++i)
      for (int v = 0; v < sensor_states_[i]; ++v) dist[state_offset_[i] + v] = std::abs(v - states[i]);
  }
  // Every labelled state's distance (and its mirror image's), and the nearest. A query that is its own
  // mirror image (s_i = s_{n-1-i}) is as far from a state as from that state's mirror image, so there
  // the images would only add a vote for the mirrored behavior to every vote: they cannot tell how the
  // user breaks the tie of a symmetric situation (avoid: "balanced, keep right"), only the user's
  // own data can. They do not vote there.
  bool symmetric = mirrored;
  for (std::size_t i = 0; symmetric && i < n / 2; ++i) symmetric = states[i] == states[n - 1 - i];
  const bool images = mirrored && !symmetric;
  double best = std::numeric_limits<double>::infinity();
  double* slot_d = slot_distance_[q].data();
  double* mirror_d = images ? mirror_distance_[q].data() : nullptr;
  for (int s = 0; s < used_; ++s) {
    if (labels_[at(s, mode)] < 0) continue;
    const int* st = &slot_states_[static_cast<std::size_t>(s) * n];
    double d = 0.0;
    for (std::size_t i = 0; i < n; ++i) d += dist[state_offset_[i] + st[i]];
    slot_d[s] = d;
    best = std::min(best, d);
    if (images) {
      double dm = 0.0;
      for (std::size_t i = 0; i < n; ++i) dm += dist[state_offset_[i] + st[n - 1 - i]];
      mirror_d[s] = dm;
      best = std::min(best, dm);
    }
  }
  votes.setZero();
  if (best == std::numeric_limits<double>::infinity()) return best;
  // Votes: the nearest one each (temperature 0), else exp(-temperature (d - best)). Distances within
  // 1e-9 of the nearest count as the nearest (VDM sums are not exact); weights below e^-30 are dropped.
  const double t = config_.temperature;
  const double reach = t > 0.0 ? 30.0 / t : 1e-9;
  auto weight = [&](double d) { return d - best <= 1e-9 ? 1.0 : (t > 0.0 ? std::exp(-t * (d - best)) : 0.0); };
  for (int s = 0; s < used_; ++s) {
    const int l = labels_[at(s, mode)];
    if (l < 0) continue;
    if (slot_d[s] - best <= reach) votes[l] += weight(slot_d[s]);
    if (images && mirror_d[s] - best <= reach) votes[mirror[l]] += weight(mirror_d[s]);
  }
  return best;
}

double StateLearner::tree_votes(const int* states, int mode, int q, Eigen::VectorXd& votes) const {
  if (tree_mode_[q] != mode || tree_version_[q] != labels_version_) fit_tree(mode, q);
  votes.setZero();
  if (tree_samples_[q] == 0) return std::numeric_limits<double>::infinity();
  int node = 0;
  const std::vector<TreeNode>& nodes = tree_nodes_[q];
  for (;;) {
    if (nodes[node].sensor == kUnexpanded) expand_tree_node(q, node);
    if (nodes[node].sensor < 0) break;
    node = states[nodes[node].sensor] <= nodes[node].threshold ? nodes[node].left : nodes[node].right;
  }
  const int m = behaviors();
  for (int b = 0; b < m; ++b) votes[b] = tree_counts_[q][static_cast<std::size_t>(node) * m + b];
  return 0.0;
}

void StateLearner::fit_tree(int mode, int q) const {
  tree_mode_[q] = mode;
  tree_version_[q] = labels_version_;
  const std::size_t n = sensor_states_.size();
  const std::vector<int>& mirror = config_.mirror;
  int count = 0;
  const int m = behaviors();
  auto add = [&](const int* st, bool mirrored, int label) {
    int* cell = &tree_cells_[q][static_cast<std::size_t>(count) * n];
    for (std::size_t i = 0; i < n; ++i) cell[i] = (state_offset_[i] + (mirrored ? st[n - 1 - i] : st[i])) * m + label;
    tree_labels_[q][count] = label;
    tree_index_[q][count] = count;
    ++count;
  };
  for (int s = 0; s < used_; ++s) {
    const int l = labels_[at(s, mode)];
    if (l >= 0) add(&slot_states_[static_cast<std::size_t>(s) * n], false, l);
  }
  if (!mirror.empty()) {
    for (int s = 0; s < used_; ++s) {
      const int l = labels_[at(s, mode)];
      if (l < 0) continue;
      // The image is the state read with the sensors reversed; where the mode labelled that state
      // itself (a self-symmetric state is its own image), the user's own label stands.
      const int* st = &slot_states_[static_cast<std::size_t>(s) * n];
      const int image = image_slot(st);
      if (image >= 0 && labels_[at(image, mode)] >= 0) continue;
      add(st, true, mirror[l]);
    }
  }
  tree_samples_[q] = count;
  tree_size_[q] = 0;
  if (count > 0) new_tree_node(q, 0, count);
}

int StateLearner::new_tree_node(int q, int begin, int end) const {
  const int node = tree_size_[q]++;
  TreeNode& t = tree_nodes_[q][node];  // the vector does not reallocate (sized at construction)
  t = TreeNode{};
  t.begin = begin;
  t.end = end;
  return node;
}

void StateLearner::expand_tree_node(int q, int node) const {
  // CART with the Gini criterion. Every sample is a distinct state (a mirror image that is a
  // labelled state is left out), so the growth ends with pure leaves; a split is taken even when
  // it lowers no impurity, since the splits below it may (the policies' rules combine sensors).
  const int m = behaviors();
  const std::size_t n = sensor_states_.size();
  const int begin = tree_nodes_[q][node].begin, end = tree_nodes_[q][node].end;
  tree_nodes_[q][node].sensor = -1;  // a leaf unless a split is found
  double* counts = &tree_counts_[q][static_cast<std::size_t>(node) * m];
  std::fill(counts, counts + m, 0.0);
  const int* index = tree_index_[q].data();
  const int* labels = tree_labels_[q].data();
  for (int j = begin; j < end; ++j) counts[labels[index[j]]] += 1.0;
  int kinds = 0;
  for (int b = 0; b < m; ++b) kinds += counts[b] > 0.0;
  if (kinds <= 1) return;
  const double total = end - begin;
  double best = std::numeric_limits<double>::infinity();
  int best_sensor = -1, best_threshold = 0;
  // One pass over the node's samples fills every sensor's (level, behavior) histogram: a sample's
  // row holds, per sensor, the index of its (level, label) cell.
  int* hist = tree_histogram_.data();
  std::fill(tree_histogram_.begin(), tree_histogram_.end(), 0);
  const int* cells = tree_cells_[q].data();
  for (int j = begin; j < end; ++j) {
    const int* row = cells + static_cast<std::size_t>(index[j]) * n;
    for (std::size_t i = 0; i < n; ++i) ++hist[row[i]];
  }
  for (std::size_t i = 0; i < n; ++i) {
    const int levels = sensor_states_[i];
    int* h = hist + static_cast<std::size_t>(state_offset_[i]) * m;
    // left = the samples with s_i <= v, accumulated over v in hist's rows (the row of v becomes the
    // counts at or below v); right = the node's counts minus left.
    for (int v = 0; v + 1 < levels; ++v) {
      int* left = h + static_cast<std::size_t>(v) * m;
      if (v > 0)
        for (int b = 0; b < m; ++b) left[b] += left[b - m];
      double nl = 0.0, sl = 0.0, sr = 0.0;
      for (int b = 0; b < m; ++b) nl += left[b];
      const double nr = total - nl;
      if (nl == 0.0 || nr == 0.0) continue;
      for (int b = 0; b < m; ++b) {
        const double l = left[b], r = counts[b] - l;
        sl += l * l;
        sr += r * r;
      }
      // weighted Gini of the children: nl (1 - sum (l_b / nl)^2) + nr (1 - sum (r_b / nr)^2)
      const double impurity = (nl - sl / nl) + (nr - sr / nr);
      if (impurity < best - 1e-12) best = impurity, best_sensor = static_cast<int>(i), best_threshold = v;
    }
  }
  if (best_sensor < 0) return;  // distinct states always split; kept for safety (a leaf)
  // s_i <= v is a cell index below the first cell of level v + 1 of sensor i.
  const int below = (state_offset_[best_sensor] + best_threshold + 1) * m;
  int* idx = tree_index_[q].data();
  int mid = begin;
  for (int j = begin; j < end; ++j) {
    if (cells[static_cast<std::size_t>(idx[j]) * n + static_cast<std::size_t>(best_sensor)] < below) std::swap(idx[j], idx[mid++]);
  }
  const int left = new_tree_node(q, begin, mid);
  const int right = new_tree_node(q, mid, end);
  TreeNode& done = tree_nodes_[q][node];
  done.sensor = best_sensor;
  done.threshold = best_threshold;
  done.left = left;
  done.right = right;
}

int StateLearner::image_slot(const int* states) const {
  if (config_.mirror.empty()) return -1;
  const std::size_t n = sensor_states_.size();
  std::int64_t image_key = 0;
  for (std::size_t i = 0; i < n; ++i) image_key += states[n - 1 - i] * radix_[i];
  return find(image_key);
}

int StateLearner::answer(const int* states, int slot, double* out, int& nearest, int& mapped) const {
  nearest = mapped = -1;
  const int m = behaviors();
  if (slot >= 0 && labels_[at(slot, current_)] >= 0) {
    store_belief(at(slot, current_), out);
    return kOwn;
  }
  const int prev = previous_;
  constexpr double kNone = std::numeric_limits<double>::infinity();
  const double best = expert_votes(states, current_, 0, votes_);
  // The previous mode's votes: for its answer while the current mode knows nothing, and for the
  // mapped expert.
  const bool need_prev = prev >= 0 && (best == kNone || config_.mapped_expert);
  const double best_prev = need_prev ? expert_votes(states, prev, 1, votes_prev_) : kNone;
  if (best == kNone) {  // the current mode knows nothing yet: the previous mode's answer
    if (prev >= 0 && slot >= 0 && labels_[at(slot, prev)] >= 0) {
      store_belief(at(slot, prev), out);
      return kPrevious;
    }
    if (best_prev != kNone) {
      const double total = votes_prev_.sum();
      for (int b = 0; b < m; ++b) out[b] = (1.0 + votes_prev_[b]) / (m + total);
      return kPrevious;
    }
    for (int b = 0; b < m; ++b) out[b] = 1.0 / m;
    return kUniform;
  }
  const double total = votes_.sum();
  for (int b = 0; b < m; ++b) out[b] = (1.0 + votes_[b]) / (m + total);
  nearest = argmax(votes_.data(), m);
  if (best_prev == kNone) return kNearest;
  // The map from previous to current labels: states labelled in both modes.
  map_.setZero();
  for (int s = 0; s < used_; ++s) {
    const int lc = labels_[at(s, current_)], lp = labels_[at(s, prev)];
    if (lc >= 0 && lp >= 0) map_(lp, lc) += 1.0;
  }
  const int a = slot >= 0 && labels_[at(slot, prev)] >= 0 ? labels_[at(slot, prev)] : argmax(votes_prev_.data(), m);
  const double row = map_.row(a).sum();
  double z = 0.0;
  for (int b = 0; b < m; ++b) z += scratch_[b] = out[b] * (1.0 + map_(a, b)) / (m + row);
  scratch_ /= z;
  mapped = argmax(scratch_.data(), m);
  const double* score = &scores_[2 * static_cast<std::size_t>(current_)];
  if (score[1] > score[0]) {
    for (int b = 0; b < m; ++b) out[b] = scratch_[b];
    return kMapped;
  }
  return kNearest;
}

void StateLearner::posterior(const int* states, double* out) const {
  check_states(states);
  int nearest, mapped;
  answer(states, find(key_unchecked(states)), out, nearest, mapped);
}

double StateLearner::evidence(const int* states) const {
  const int slot = find(key_unchecked(states));
  return slot < 0 ? 0.0 : stores_[at(slot, current_)].total();
}

double StateLearner::confidence(const int* states, const double* belief) const {
  const SignificanceConfig* sig = std::get_if<SignificanceConfig>(&rule());
  return confidence_of_best(belief, behaviors(), evidence(states), 1.0, sig ? sig->u : 0.5);
}

int StateLearner::act(const int* states) const {
  posterior(states, belief_.data());
  return argmax(belief_.data(), behaviors());
}

int StateLearner::fresh_states() const {
  int n = 0;
  for (int s = 0; s < used_; ++s) n += labels_[at(s, current_)] >= 0;
  return n;
}

std::vector<std::int64_t> StateLearner::changes() const {
  std::vector<std::int64_t> out;
  const std::int64_t n = std::min<std::int64_t>(change_count_, kChangeHistory);
  for (std::int64_t c = change_count_ - n; c < change_count_; ++c) out.push_back(changes_[static_cast<std::size_t>(c) % kChangeHistory]);
  return out;
}

std::vector<int> StateLearner::change_modes() const {
  std::vector<int> out;
  const std::int64_t n = std::min<std::int64_t>(change_count_, kChangeHistory);
  for (std::int64_t c = change_count_ - n; c < change_count_; ++c) out.push_back(change_modes_[static_cast<std::size_t>(c) % kChangeHistory]);
  return out;
}

int StateLearner::label(const int* states) const {
  const int slot = find(key(states));
  return slot < 0 ? -1 : labels_[at(slot, current_)];
}

bool StateLearner::is_fresh(const int* states) const { return label(states) >= 0; }

int StateLearner::label_in(const int* states, int mode) const {
  if (mode < 0 || mode >= config_.modes)
    throw std::invalid_argument("mode = " + std::to_string(mode) + " is out of range: allowed are 0.." + std::to_string(config_.modes - 1));
  const int slot = find(key(states));
  return slot < 0 ? -1 : labels_[at(slot, mode)];
}

int StateLearner::source(const int* states) const {
  check_states(states);
  int nearest, mapped;
  return answer(states, find(key_unchecked(states)), belief_.data(), nearest, mapped);
}

void StateLearner::experts(const int* states, int& nearest, int& mapped) const {
  check_states(states);
  answer(states, find(key_unchecked(states)), belief_.data(), nearest, mapped);
}

std::string StateLearner::checkpoint_payload() const {
  using nlohmann::json;
  json slots = json::array();
  for (int s = 0; s < used_; ++s) {
    json cells = json::array();
    for (int q = 0; q < config_.modes; ++q) {
      const std::size_t c = at(s, q);
      if (stores_[c].offers() == 0 && newest_[c] < 0) cells.push_back(nullptr);
      else cells.push_back({{"newest", newest_[c]}, {"born", born_[c]}, {"store", store_to_json(stores_[c])}});
    }
    slots.push_back({{"key", keys_[s]}, {"last", last_[s]}, {"modes", cells}});
  }
  json modes = json::array();
  for (int q = 0; q < config_.modes; ++q) {
    modes.push_back({{"used", mode_used_[q] != 0}, {"active", mode_active_[q]}, {"left", mode_left_[q]},
                     {"scores", {scores_[2 * static_cast<std::size_t>(q)], scores_[2 * static_cast<std::size_t>(q) + 1]}}});
  }
  json ring = json::array();
  for (int r = 0; r < ring_size_; ++r) ring.push_back({ring_keys_[r], ring_ticks_[r]});
  const auto window = static_cast<int>(surprise_keys_.size());
  json surprises = json::array(), hints = json::array();
  for (int i = surprise_size_ - 1; i >= 0; --i) {  // oldest first
    const int a = (surprise_head_ - 1 - i + window) % window;
    surprises.push_back({surprise_keys_[a], surprise_ticks_[a], surprise_behaviors_[a]});
  }
  for (int i = hint_size_ - 1; i >= 0; --i) {
    const int a = (hint_head_ - 1 - i + window) % window;
    hints.push_back({hint_keys_[a], hint_ticks_[a], hint_modes_[a], hint_surprise_[a] != 0});
  }
  const json payload = {{"behaviors", behaviors()},
                        {"sensor_states", sensor_states_},
                        {"rule", rule_to_json(rule())},
                        {"capacity", config_.capacity},
                        {"change_states", config_.change_states},
                        {"change_window", config_.change_window},
                        {"modes", config_.modes},
                        {"recall_states", config_.recall_states},
                        {"merge_states", config_.merge_states},
                        {"distance", distance_name(config_.distance)},
                        {"temperature", config_.temperature},
                        {"mirror", config_.mirror},
                        {"generalizer", generalizer_name(config_.generalizer)},
                        {"mapped_expert", config_.mapped_expert},
                        {"recall_by_generalizer", config_.recall_by_generalizer},
                        {"prior_store", store_to_json(prior_store_)},
                        {"tick", tick_},
                        {"current", current_},
                        {"previous", previous_},
                        {"mode_state", modes},
                        {"changes", changes()},
                        {"change_modes", change_modes()},
                        {"change_count", change_count_},
                        {"recall_count", recall_count_},
                        {"ring", ring},
                        {"surprises", surprises},
                        {"hints", hints},
                        {"slots", slots}};
  return payload.dump();
}

StateLearner StateLearner::from_checkpoint_payload(const std::string& payload) {
  using nlohmann::json;
  const json j = json::parse(payload);
  check_keys(j, {"behaviors", "sensor_states", "rule", "capacity", "change_states", "change_window", "modes", "recall_states",
                 "merge_states", "distance", "temperature", "mirror", "generalizer", "mapped_expert", "recall_by_generalizer", "prior_store", "tick", "current", "previous", "mode_state", "changes", "change_modes", "change_count",
                 "recall_count", "ring", "surprises", "hints", "slots"},
             "StateLearner checkpoint");
  const auto bad = [](const std::string& what) { return std::invalid_argument("StateLearner checkpoint: " + what); };
  StateLearnerConfig config;
  config.capacity = strict_value<int>(j.at("capacity"), "capacity");
  config.change_states = strict_value<int>(j.at("change_states"), "change_states");
  config.change_window = strict_value<int>(j.at("change_window"), "change_window");
  config.modes = strict_value<int>(j.at("modes"), "modes");
  config.recall_states = strict_value<int>(j.at("recall_states"), "recall_states");
  config.merge_states = strict_value<int>(j.at("merge_states"), "merge_states");
  // Absent in checkpoints written before the generalizer's distance and mirror: today's defaults.
  if (j.contains("distance")) config.distance = distance_from_name(strict_value<std::string>(j.at("distance"), "distance"));
  if (j.contains("temperature")) config.temperature = strict_value<double>(j.at("temperature"), "temperature");
  if (j.contains("mirror")) config.mirror = strict_vector<int>(j.at("mirror"), "mirror");
  if (j.contains("generalizer")) config.generalizer = generalizer_from_name(strict_value<std::string>(j.at("generalizer"), "generalizer"));
  if (j.contains("mapped_expert")) config.mapped_expert = strict_value<bool>(j.at("mapped_expert"), "mapped_expert");
  if (j.contains("recall_by_generalizer"))
    config.recall_by_generalizer = strict_value<bool>(j.at("recall_by_generalizer"), "recall_by_generalizer");
  StateLearner l(strict_value<int>(j.at("behaviors"), "behaviors"), strict_vector<int>(j.at("sensor_states"), "sensor_states"), rule_from_json(j.at("rule")), config);
  restore_store(l.prior_store_, j.at("prior_store"));
  estimate_distribution(l.prior_store_.counts(), estimator_of(l.rule()), l.prior_);
  l.tick_ = strict_value<std::int64_t>(j.at("tick"), "tick");
  if (l.tick_ < 0) throw bad("tick must be >= 0");
  l.current_ = strict_value<int>(j.at("current"), "current");
  l.previous_ = strict_value<int>(j.at("previous"), "previous");
  if (l.current_ < 0 || l.current_ >= config.modes) throw bad("current mode out of range");
  if (l.previous_ < -1 || l.previous_ >= config.modes || l.previous_ == l.current_) throw bad("previous mode out of range");
  const json& modes = j.at("mode_state");
  if (!modes.is_array() || modes.size() != static_cast<std::size_t>(config.modes)) throw bad("mode_state needs one entry per mode");
  for (int q = 0; q < config.modes; ++q) {
    const json& e = modes.at(static_cast<std::size_t>(q));
    check_keys(e, {"used", "active", "left", "scores"}, "StateLearner checkpoint mode");
    l.mode_used_[q] = strict_value<bool>(e.at("used"), "used") ? 1 : 0;
    l.mode_active_[q] = strict_value<std::int64_t>(e.at("active"), "active");
    l.mode_left_[q] = e.contains("left") ? strict_value<std::int64_t>(e.at("left"), "left") : -1;  // absent before the lag rule
    if (l.mode_left_[q] < -1 || l.mode_left_[q] > l.tick_) throw bad("a mode's left observation must be in [-1, tick]");
    const std::vector<double> sc = strict_vector<double>(e.at("scores"), "scores");
    if (sc.size() != 2 || !(sc[0] >= 0.0 && sc[0] <= 1.0 / (1.0 - kScoreDecay)) || !(sc[1] >= 0.0 && sc[1] <= 1.0 / (1.0 - kScoreDecay)))
      throw bad("a mode's expert scores must be two numbers in [0, 10]");
    l.scores_[2 * static_cast<std::size_t>(q)] = sc[0];
    l.scores_[2 * static_cast<std::size_t>(q) + 1] = sc[1];
  }
  if (!l.mode_used_[l.current_]) throw bad("the current mode is not in use");
  const json& slots = j.at("slots");
  if (slots.size() > static_cast<std::size_t>(config.capacity)) {
    throw bad(std::to_string(slots.size()) + " slots exceed the capacity " + std::to_string(config.capacity));
  }
  std::int64_t states_total = 1;
  for (int c : l.sensor_states_) states_total *= c;
  for (const json& s : slots) {
    check_keys(s, {"key", "last", "modes"}, "StateLearner checkpoint slot");
    const std::int64_t key = strict_value<std::int64_t>(s.at("key"), "key");
    if (key < 0 || key >= states_total) throw bad("a slot key is out of range");
    if (l.find(key) >= 0) throw bad("a state appears in two slots");
    const int slot = l.take_slot(key);
    l.last_[slot] = strict_value<std::int64_t>(s.at("last"), "last");
    const json& cells = s.at("modes");
    if (!cells.is_array() || cells.size() != static_cast<std::size_t>(config.modes)) throw bad("a slot needs one entry per mode");
    for (int q = 0; q < config.modes; ++q) {
      const json& c = cells.at(static_cast<std::size_t>(q));
      if (c.is_null()) continue;
      check_keys(c, {"newest", "born", "store"}, "StateLearner checkpoint cell");
      const std::size_t cell = l.at(slot, q);
      l.newest_[cell] = strict_value<int>(c.at("newest"), "newest");
      if (l.newest_[cell] < -1 || l.newest_[cell] >= l.behaviors()) throw bad("a slot's newest behavior is out of range");
      restore_store(l.stores_[cell], c.at("store"));
      // "born" came with the lag rule; an older checkpoint's cells count as born at the start (never in a lag)
      l.born_[cell] = c.contains("born") ? strict_value<std::int64_t>(c.at("born"), "born") : 0;
      if (l.born_[cell] < -1 || l.born_[cell] > l.tick_) throw bad("a cell's born observation must be in [-1, tick]");
      l.labels_[cell] = l.compute_label(cell);
      ++l.labels_version_;
    }
  }
  const json& ring = j.at("ring");
  if (ring.size() > static_cast<std::size_t>(config.change_states)) throw bad("the contradiction ring is longer than change_states");
  for (const json& r : ring) {
    l.ring_keys_[l.ring_size_] = strict_value<std::int64_t>(r.at(0), "ring[] key");
    l.ring_ticks_[l.ring_size_] = strict_value<std::int64_t>(r.at(1), "ring[] observation");
    ++l.ring_size_;
  }
  const auto window = static_cast<std::size_t>(config.change_window);
  const json& surprises = j.at("surprises");
  const json& hints = j.at("hints");
  if (surprises.size() > window || hints.size() > window) throw bad("the surprise and hint rings hold at most change_window entries");
  for (const json& e : surprises) {
    const int b = strict_value<int>(e.at(2), "surprises[] behavior");
    if (b < 0 || b >= l.behaviors()) throw bad("a surprise's behavior is out of range");
    l.surprise_keys_[l.surprise_head_] = strict_value<std::int64_t>(e.at(0), "surprises[] key");
    l.surprise_ticks_[l.surprise_head_] = strict_value<std::int64_t>(e.at(1), "surprises[] observation");
    l.surprise_behaviors_[l.surprise_head_] = b;
    l.surprise_head_ = (l.surprise_head_ + 1) % static_cast<int>(window);
    ++l.surprise_size_;
  }
  for (const json& e : hints) {
    const int q = strict_value<int>(e.at(2), "hints[] mode");
    if (q < 0 || q >= config.modes) throw bad("a recall hint's mode is out of range");
    l.hint_keys_[l.hint_head_] = strict_value<std::int64_t>(e.at(0), "hints[] key");
    l.hint_ticks_[l.hint_head_] = strict_value<std::int64_t>(e.at(1), "hints[] observation");
    l.hint_modes_[l.hint_head_] = q;
    l.hint_surprise_[l.hint_head_] = strict_value<bool>(e.at(3), "hints[] surprise") ? 1 : 0;
    l.hint_head_ = (l.hint_head_ + 1) % static_cast<int>(window);
    ++l.hint_size_;
  }
  const std::vector<std::int64_t> changes = strict_vector<std::int64_t>(j.at("changes"), "changes");
  const std::vector<int> change_modes = strict_vector<int>(j.at("change_modes"), "change_modes");
  if (changes.size() != change_modes.size() || changes.size() > kChangeHistory) throw bad("changes and change_modes must match (at most 64)");
  l.change_count_ = strict_value<std::int64_t>(j.at("change_count"), "change_count");
  l.recall_count_ = strict_value<std::int64_t>(j.at("recall_count"), "recall_count");
  if (l.change_count_ < static_cast<std::int64_t>(changes.size())) throw bad("change_count is below the changes listed");
  if (l.recall_count_ < 0 || l.recall_count_ > l.change_count_) throw bad("recall_count must be in [0, change_count]");
  for (std::size_t c = 0; c < changes.size(); ++c) {
    if (change_modes[c] < 0 || change_modes[c] >= config.modes) throw bad("a change's mode is out of range");
    const std::int64_t index = l.change_count_ - static_cast<std::int64_t>(changes.size()) + static_cast<std::int64_t>(c);
    l.changes_[static_cast<std::size_t>(index) % kChangeHistory] = changes[c];
    l.change_modes_[static_cast<std::size_t>(index) % kChangeHistory] = change_modes[c];
  }
  l.recount_stored();
  return l;
}

}  // namespace rapidadapt
