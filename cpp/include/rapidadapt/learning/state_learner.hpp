#pragma once
// The state-keyed policy learner (design.md §4.11): per visited discretized state one evidence
// store per remembered policy ("mode"), change detection that switches to another mode (a policy
// taught before, recalled, or a new one), and a generalizer for states the current mode has not
// been taught, chosen online between two experts.
//
// Slots and modes. At most `capacity` states are held, each in a slot reserved at construction: its
// key (the mixed-radix index of s, sensor 0 most significant), the observation of its last visit,
// and for each of the `modes` policies an EvidenceStore over the m behaviors with the learner's
// keeping rule, its label (the argmax of the store's counts; ties: the newest kept datum's behavior
// among the tied) and the last behavior demonstrated there under that mode. An open-addressing
// table (2^k >= 2 capacity entries, linear probing, backward-shift deletion) maps keys to slots.
// When every slot is used, the least recently visited slot with no label in the current mode is
// evicted, else the least recently visited one (all its modes' stores are cleared).
//
// observe(s, b), in this order:
//  1. The behavior store over B takes b (the thesis' P(B), for the log).
//  2. The learner's answer before the datum is computed (as posterior(s)); if it is not b, the
//     datum is a *surprise* and is kept in a ring of the last `change_window` observations.
//  3. Contradiction: the current mode's store of s holds a datum and its label is not b. A
//     deterministic policy never contradicts itself in a state, so this is evidence that the user
//     changed the policy. When `change_states` distinct states were contradicted within the last
//     `change_window` observations, a change is declared (4). Lag rule: a contradicted cell born
//     within `change_window` observations before a change last left the current mode was taught
//     in the lag before that change was detected; it is cleared, not taken as evidence.
//     Recall hint: the current mode has no label at s and another mode m holds exactly b there
//     (the most recently active such m; not the mode a change left within the last window, whose
//     contradiction is the newer evidence); failing such an m, with the mirror, the most recently
//     active m holding b's mirror image at s's image, where neither m holds s nor the current
//     mode the image. When m collected `recall_states` hints at distinct
//     states within the window where the answer was wrong, or `recall_states` hints of any kind
//     while m and the current mode are the same policy (below), a change to m is proposed (4).
//  4. Change: every other mode in use is scored on the surprises in the ring that the current mode
//     still does not explain (+1 where its label at the surprise's state is the demonstrated
//     behavior, -1 where it is another; with config.recall_by_generalizer, where it holds no
//     label there, its generalizer's answer counts +-1/2). A proposed m is taken if it is the same policy as the
//     current mode, or else if it scores best with at least `recall_states`; a contradiction takes
//     the best mode scoring above 0 (ties: the more recently active). Taking a mode in use is a
//     recall. At a recall from another policy, the recalled mode's cells born within 2 x `change_window` observations
//     before it was last left are dropped where the mode left answers as they do and the
//     recalled mode's generalizer without them does not (lag data of the other policy).
//     If the mode left is the same policy as the recalled one (it was made too early),
//     its labelled cells are moved into the recalled mode (the newer data win), it is freed, and
//     the previous mode stays; otherwise the mode left becomes the *previous* mode. If no mode
//     qualifies, an unused mode, else the least recently active other one (cleared), becomes
//     current: a new policy. The rings are cleared.
//     Same policy (modes a, b): at least `merge_states` shared labelled states (1 when folding
//     after a recall), at most one in ten of them disagreeing. With the mirror, a state a labelled
//     whose image only b labelled is shared too, compared through the mirror.
//  5. The current mode's store of s takes b, judged by the keeping rule; its label is updated.
//
// posterior(s):
//  - the current mode has a label at s: its store answers (the keeping rule's estimator);
//  - else, if the current mode has labels anywhere, the generalizer. Two experts:
//      nearest (config.generalizer = nearest, the default): the current mode's labelled states at
//               the smallest distance d vote (one vote each;
//               with temperature t > 0 every labelled state votes exp(-t (d - d_min))),
//               Bel_nn = (1 + votes_b) / (m + all votes). d is config.distance: levels, sum_i |s_i - s'_i|,
//               or vdm, the value difference metric of the mode's labels (a sensor whose levels go with
//               the same behaviors adds nothing). With config.mirror every labelled state also votes
//               as its mirror image (sensors reversed, label mirrored), except at a query that is its
//               own mirror image;
//      tree (config.generalizer = tree, in place of nearest): a classification tree (CART, Gini)
//               over the ordinal splits "s_i <= v" fitted to the current mode's labelled states (one
//               sample each; with config.mirror also their mirror images, except an image that is
//               itself a labelled state of the mode: there the user's own label stands). It splits
//               until every leaf is pure; the split is the one with the least weighted Gini impurity of
//               its two children, ties to the lowest (sensor, v). The labelled states in the leaf of s
//               vote: Bel_nn = (1 + votes_b) / (m + all votes). The tree is refitted only when a
//               label changed since it was fitted, at the next query that needs it;
//      mapped:  the previous mode's label a at s (its own, else its nearest states' vote) and the
//               map C[a][b] = number of states labelled a in the previous mode and b in the current
//               one: Bel_map ∝ Bel_nn(b) * (1 + C[a][b]) / (m + sum_b' C[a][b']). It learns how the
//               new policy relates to the old one ("where avoid turned, approach goes ahead").
//    (config.mapped_expert = false: no mapped expert, the first one answers.)
//    Each mode scores both experts on its own first visits (a state with no label in the mode):
//    score <- 0.9 score + [expert's argmax == b]; the expert with the higher score answers (ties:
//    nearest). Both start at 1.
//  - else the previous mode's answer at s (its store, else its nearest states' vote);
//  - else uniform.
//  act() is the argmax, the lowest index on ties.
//
// With modes = 1 a declared change clears the one mode (a new policy every time).
//
// Cost: observe is one table probe, one store offer and one posterior (O(1) where the current mode
// knows s, O(capacity * n) elsewhere; the tree: O(depth) per query once grown, a refit O(L) for L
// labelled states, and each node split when a query first reaches it O(n) per sample of the node,
// depth <= sum_i (sensor_states[i] - 1)), plus O(change_window) probes when a change is declared and
// O(capacity) when a mode is recycled; posterior is O(1) or O(capacity * n). Memory: capacity *
// modes stores, two rings of change_window entries. Nothing is allocated after construction.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rapidadapt/learning/learner.hpp"

namespace rapidadapt {

enum class StateDistance : int { levels = 0, vdm = 1 };
const char* distance_name(StateDistance d);
StateDistance distance_from_name(const std::string& name);  // throws, naming the allowed

// The generalizer's first expert (design.md §4.11): the nearest labelled states, or a
// classification tree over the labelled states.
enum class StateGeneralizer : int { nearest = 0, tree = 1 };
const char* generalizer_name(StateGeneralizer g);
StateGeneralizer generalizer_from_name(const std::string& name);  // throws, naming the allowed

struct StateLearnerConfig {
  int capacity = 1024;       // states held at most, in [1, 2^24]
  int change_states = 2;     // distinct contradicted states that declare a change, >= 1
  int change_window = 200;   // ... within this many observations (200 = 10 s at 20 Hz), >= 1
  int modes = 4;             // policies remembered at once, in [1, 64]
  int recall_states = 2;     // distinct states where another mode was right and the answer wrong, >= 1
  int merge_states = 8;      // labelled states two modes must share (<= 1 in 10 disagreeing) to be one policy, >= 1
  // The nearest expert's distance between states (design.md §4.11, "Generalizer"):
  //   levels: sum_i |s_i - s'_i|, every sensor and every step alike;
  //   vdm:    the value difference metric of the mode's own labels, sum_i sum_b |P(b | s_i) - P(b | s'_i)|
  //           with P(b | sensor i at level v) = (1 + labelled states with s_i = v and label b) / (m + those
  //           with s_i = v): a sensor that does not tell the behaviors apart adds nothing.
  StateDistance distance = StateDistance::levels;
  // Vote weight of a labelled state at distance d from s: exp(-temperature (d - d_min)), with d_min the
  // nearest's; 0 (the default): only the nearest states vote, one vote each. In [0, 1e6].
  double temperature = 0.0;
  // Left-right symmetry, empty: none. mirror[b] is behavior b seen in a mirror (e.g. forward, left,
  // right -> {0, 2, 1}); sensor i is sensor n-1-i in the mirror (the thesis' sensors are placed
  // symmetrically about the heading). With it, every labelled state also votes mirrored (sensors
  // reversed, label mirror[label]) in the generalizer; the mode's own stores are not touched.
  // A permutation of 0..m-1 that is its own inverse; sensor i and n-1-i need the same state count.
  // It applies to both generalizers (the tree also fits the images, except where a labelled state is).
  std::vector<int> mirror;
  // nearest: the labelled states nearest by `distance` vote (with `temperature`); tree: the labelled
  // states in the query's leaf of a classification tree over "s_i <= v" vote. distance and
  // temperature are the nearest expert's: with tree they must stay at levels and 0.
  StateGeneralizer generalizer = StateGeneralizer::nearest;
  // The mapped expert (previous mode's label through the label map) competes with the first one;
  // false: the first expert always answers.
  bool mapped_expert = true;
  // At a change, a mode that holds no label at a surprise's state is scored there by its
  // generalizer's answer, at half the weight of a label (labels decide where they disagree), so
  // that an old policy is recalled when the user returns to it in states it never labelled.
  bool recall_by_generalizer = false;
  void validate() const;     // throws std::invalid_argument naming the field
};

class StateLearner final : public Learner {
 public:
  // m >= 2 behaviors; sensor_states[i] >= 2 (at least one sensor; the product of all must stay
  // below 2^62 so that a state fits its key).
  StateLearner(int m, std::vector<int> sensor_states, KeepingRule rule = SignificanceConfig{},
               StateLearnerConfig config = {});
  static StateLearner from_checkpoint_payload(const std::string& payload);

  std::string type_name() const override { return "StateLearner"; }
  int behaviors() const override { return prior_store_.behaviors(); }
  const std::vector<int>& sensor_states() const override { return sensor_states_; }
  const KeepingRule& rule() const override { return prior_store_.rule(); }
  const StateLearnerConfig& config() const { return config_; }

  const LearnerVerdict& observe(const int* states, int b) override;
  const Eigen::VectorXd& prior() const override { return prior_; }
  void posterior(const int* states, double* out) const override;
  int act(const int* states) const override;
  double stored() const override { return stored_; }  // data in every mode's stores
  // Asking (design.md §4.12): the data the current mode's store of s holds (0: the current policy
  // was never taught s, whatever the generalizer says), and the degree of confidence of the best
  // behavior given that evidence.
  double evidence(const int* states) const override;
  double confidence(const int* states, const double* belief) const override;

  // How posterior(s) answers.
  enum Source : int { kOwn = 0, kNearest = 1, kMapped = 2, kPrevious = 3, kUniform = 4 };

  // Introspection (tests, reports).
  std::int64_t key(const int* states) const;  // validates the states
  int states_held() const { return used_; }   // slots in use
  int fresh_states() const;                   // slots with a label in the current mode
  int mode() const { return current_; }       // the current mode, in [0, modes)
  int previous_mode() const { return previous_; }  // -1: none yet
  std::int64_t observations() const { return tick_; }
  // Observations (1-based counts) at which a change was declared, and the mode it switched to,
  // the newest last; at most the last 64 are kept.
  std::vector<std::int64_t> changes() const;
  std::vector<int> change_modes() const;
  std::int64_t change_count() const { return change_count_; }
  std::int64_t recall_count() const { return recall_count_; }  // changes that went to a mode in use
  // The label the current mode holds for s (-1: none) and whether it has one.
  int label(const int* states) const;
  int label_in(const int* states, int mode) const;  // the label mode (in [0, modes)) holds for s, -1: none
  bool is_fresh(const int* states) const;
  int source(const int* states) const;  // a Source
  // The generalizer's two experts' choices at s (argmax; -1 where an expert has nothing to go on or
  // the current mode knows s).
  void experts(const int* states, int& nearest, int& mapped) const;

  std::string checkpoint_payload() const override;
  std::unique_ptr<Learner> clone() const override { return std::make_unique<StateLearner>(*this); }

 private:
  static constexpr int kEmpty = -1;
  std::size_t at(int slot, int mode) const { return static_cast<std::size_t>(slot) * static_cast<std::size_t>(config_.modes) + mode; }
  std::int64_t key_unchecked(const int* states) const;
  int find(std::int64_t key) const;  // slot or -1
  // The slot of the mirror image of `states` (sensors reversed), or -1: no mirror configured, the
  // image not held, or `states` its own image.
  int image_slot(const int* states) const;
  // The answer of `mode` at the state of `slot` (`states`): its label, else its generalizer's
  // (scratch set 1); -1 when the mode knows nothing.
  int mode_answer(int mode, int slot, const int* states) const;
  // At a recall of `recalled`, drops its cells taught in the lag before it was last left that
  // hold the policy of mode `other` and not its own (step 4 above).
  void drop_lag_cells(int recalled, int other);
  void table_insert(std::int64_t key, int slot);
  void table_erase(std::int64_t key);
  int take_slot(std::int64_t key);  // a slot for a new key (evicts when full)
  int compute_label(std::size_t cell) const;
  // posterior(s) with the slot of s (or -1); also the two experts' argmax (-1: not available).
  int answer(const int* states, int slot, double* out, int& nearest, int& mapped) const;
  // The nearest expert of mode `mode` for s into votes (m entries), with scratch set q (0: current,
  // 1: previous); returns the nearest labelled state's distance (infinity: the mode has no label).
  double nearest_votes(const int* states, int mode, int q, Eigen::VectorXd& votes) const;
  // The tree expert, alike: the votes of the labelled states in s's leaf; returns 0, or infinity
  // when the mode has no label. Refits the tree of set q when its mode or labels changed.
  double tree_votes(const int* states, int mode, int q, Eigen::VectorXd& votes) const;
  double expert_votes(const int* states, int mode, int q, Eigen::VectorXd& votes) const {
    return config_.generalizer == StateGeneralizer::tree ? tree_votes(states, mode, q, votes) : nearest_votes(states, mode, q, votes);
  }
  void fit_tree(int mode, int q) const;
  int new_tree_node(int q, int begin, int end) const;  // an unexpanded node for samples [begin, end) of set q
  void expand_tree_node(int q, int node) const;       // its split (two unexpanded children) or a leaf
  void note_surprise(std::int64_t key, int b);
  bool note_contradiction(std::int64_t key);
  int note_recall(std::int64_t key, int mode, bool surprise);  // bit 0: surprise route, bit 1: agreement
  bool same_policy(int a, int b, int at_least) const;  // labels agree wherever both hold one, in >= at_least states
  void declare_change(int hinted);  // hinted: the mode a recall names, -1 after a contradiction
  void clear_mode(int mode);
  void store_belief(std::size_t cell, double* out) const;
  void decode(std::int64_t key, int* out) const;
  void recount_stored();

  std::vector<int> sensor_states_;
  std::vector<std::int64_t> radix_;  // radix_[i] = prod_{j > i} sensor_states_[j]
  StateLearnerConfig config_;
  EvidenceStore prior_store_;
  Eigen::VectorXd prior_;
  // slots
  std::vector<std::int64_t> keys_;
  std::vector<std::int64_t> last_;
  std::vector<int> slot_states_;  // capacity x n decoded states, for the generalizer
  // cells: slot x mode
  std::vector<EvidenceStore> stores_;
  std::vector<int> labels_, newest_;
  std::vector<std::int64_t> born_;  // observation of the cell's first datum since it was cleared (-1: none)
  int used_ = 0;
  // modes
  int current_ = 0, previous_ = -1;
  std::vector<char> mode_used_;
  std::vector<std::int64_t> mode_active_;  // observation of the mode's last datum
  std::vector<std::int64_t> mode_left_;    // observation at which a change last left the mode (-1: never)
  std::vector<double> scores_;             // modes x 2: nearest, mapped
  // key -> slot table
  std::vector<std::int64_t> table_keys_;
  std::vector<int> table_slots_;
  std::size_t mask_ = 0;
  // change detection: the last change_states contradictions at distinct states
  std::vector<std::int64_t> ring_keys_, ring_ticks_;
  int ring_size_ = 0;
  // surprises and recall hints of the last change_window observations (ring buffers)
  std::vector<std::int64_t> surprise_keys_, surprise_ticks_;
  std::vector<int> surprise_behaviors_;
  int surprise_head_ = 0, surprise_size_ = 0;
  std::vector<std::int64_t> hint_keys_, hint_ticks_;
  std::vector<int> hint_modes_;
  std::vector<char> hint_surprise_;
  int hint_head_ = 0, hint_size_ = 0;
  std::int64_t tick_ = 0;
  std::vector<std::int64_t> changes_;  // ring of the last 64 change ticks
  std::vector<int> change_modes_;      // ... and the mode each switched to
  std::int64_t change_count_ = 0, recall_count_ = 0;
  double stored_ = 0.0;
  mutable Eigen::VectorXd votes_, votes_prev_, scratch_;  // generalizer scratch
  mutable Eigen::MatrixXd map_;                           // m x m: previous label -> current label
  // Generalizer scratch, sized at construction: per sensor i its states start at state_offset_[i]
  // (the sum of the earlier sensors' state counts). For the current mode [0] and the previous [1]:
  // label counts per (sensor state, behavior), the distance of every sensor state to the query's,
  // and every slot's distance (plain, mirrored).
  std::vector<int> state_offset_;
  mutable std::vector<double> level_counts_[2], level_distance_[2], slot_distance_[2], mirror_distance_[2];
  // The vdm's counts of set q are those of mode counted_mode_[q] at labels_version_ counted_version_[q];
  // every change of a label anywhere bumps labels_version_.
  std::uint64_t labels_version_ = 0;
  mutable std::uint64_t counted_version_[2] = {0, 0};
  mutable int counted_mode_[2] = {-1, -1};
  // The tree of set q (generalizer = tree), sized at construction for 2 capacity samples: per
  // sample and sensor i its histogram cell (state_offset_[i] + s_i) * m + label (row-major, n
  // each), the samples' labels, an index permutation the growth partitions, the nodes with m label
  // counts each, and the (sensor state x behavior) histogram of a split search. Fitted for mode
  // tree_mode_[q] at labels_version_ tree_version_[q]. Grown lazily: a node is split only when a
  // query reaches it (sensor kUnexpanded until then; a leaf has sensor -1). A node's split depends
  // only on its own samples, so the nodes a query meets are the ones the whole tree would have.
  static constexpr int kUnexpanded = -2;
  struct TreeNode {
    int sensor = kUnexpanded, threshold = 0, left = -1, right = -1;
    int begin = 0, end = 0;  // its samples: tree_index_[q][begin, end)
  };
  mutable std::vector<int> tree_cells_[2], tree_labels_[2], tree_index_[2], tree_histogram_;
  mutable std::vector<TreeNode> tree_nodes_[2];
  mutable std::vector<double> tree_counts_[2];
  mutable int tree_samples_[2] = {0, 0}, tree_size_[2] = {0, 0};
  mutable std::uint64_t tree_version_[2] = {0, 0};
  mutable int tree_mode_[2] = {-1, -1};
  mutable Eigen::VectorXd belief_;                        // scratch for act() and observe()
  LearnerVerdict verdict_;
};

}  // namespace rapidadapt
