#pragma once
// A discrete Bayesian network on a polytree, solved with Pearl's lambda/pi message passing
// (thesis Eq. 3.1-3.3; Pearl 1988, ch. 4.3). design.md §4.8.
//
// Contract
// - Variables have a name (unique, non-empty) and a cardinality >= 1; states are 0..card-1.
// - Edges are directed parent -> child. A node may have any number of parents; the graph must be a
//   polytree (a forest when directions are ignored): add_edge rejects an edge that would close a
//   directed cycle or an undirected loop, in near-constant time (a union-find over the
//   components; a breadth-first search only words the error of a rejected edge).
// - The CPT of a variable with parents U1..Uk (in edge-insertion order) and cardinality c has the
//   shape (card U1, ..., card Uk, c): the last axis is the child and every row is a distribution
//   (Eq. 3.1). As a matrix it has prod(card Ui) rows, the first parent varying slowest (numpy's C
//   order), and c columns. A root's CPT is its prior, one row.
// - Evidence: hard (one state) or soft/virtual (a non-negative likelihood vector, not all zero).
//   Changing evidence never rebuilds the structure; only the messages are recomputed.
// - belief(v) = P(v | evidence), normalised. Evidence of probability zero is an error at query time.
// - Every error is std::invalid_argument whose message says what was wrong and what is allowed
//   (save/load: std::runtime_error when the file cannot be opened).
// - After compile() (implicit on the first query) a query allocates nothing: every message buffer
//   is preallocated, in one buffer laid out in the breadth-first order of the passes.
// - Propagation is incremental. Every component is rooted at its lowest-index variable; an upward
//   message (towards that root) is recomputed only when evidence or a CPT below it changed, so a
//   query after changing evidence on k variables recomputes the paths from those k variables to
//   their roots, then the downward messages on the path from the root to the target that are not
//   current. Setting the same hard state again, or clearing absent evidence, changes nothing. The
//   belief of every variable already asked for since the last change stays current.
// - BeliefQuery / belief_batch use the same engine: a row costs what the per-query API costs for
//   the same evidence changes. A naive-Bayes network (one root, every other variable a
//   leaf child of it; variable 0 is the root) has a fast path for the root's belief;
//   set_fast_path(false) turns it off so that tests can compare it with the general engine.
// - Not thread-safe: a query writes the network's message buffers. Use one network per thread.
#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace rapidadapt {

// Row-major so that one CPT row (one parent configuration) is contiguous.
using CptMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A prepared query: which variable to read and which variables each evidence row observes.
struct BeliefQuery {
  int target = -1;
  std::vector<int> observed;
  std::uint64_t structure = 0;  // the network structure it was made for (unique id)
};

class BeliefNetwork {
 public:
  static constexpr int kMaxCard = 1 << 16;  // the largest cardinality of a variable

  // --- structure -----------------------------------------------------------------------------
  int add_variable(const std::string& name, int card);  // returns the variable's index
  void add_edge(const std::string& parent, const std::string& child);
  // table: prod(parent cards) rows x card columns.
  void set_cpt(const std::string& name, const CptMatrix& table);
  // The N-d form: shape must be (parent cards..., card); values in C order.
  void set_cpt(const std::string& name, const std::vector<int>& shape, const double* values);

  int size() const { return static_cast<int>(nodes_.size()); }
  int index(const std::string& name) const;  // throws on an unknown name
  bool has_variable(const std::string& name) const { return by_name_.count(name) != 0; }
  const std::string& name(int var) const { return node(var).name; }
  int cardinality(int var) const { return node(var).card; }
  const std::vector<int>& parents(int var) const { return node(var).parents; }
  const std::vector<int>& children(int var) const { return node(var).children; }
  bool has_cpt(int var) const { return node(var).cpt.size() > 0; }
  const CptMatrix& cpt(int var) const;        // throws when not set
  std::vector<int> cpt_shape(int var) const;  // (parent cards..., card)

  // Validates the structure and every CPT and preallocates the message buffers. Called by the
  // first query; call it yourself to get the errors early.
  void compile();
  bool is_naive_bayes();  // compiles if needed
  void set_fast_path(bool on);
  bool fast_path() const { return fast_path_; }

  // --- evidence ------------------------------------------------------------------------------
  // Inline: the hot part of a query loop; anything out of range goes to the checked path.
  void set_evidence(int var, int state) {
    if (static_cast<size_t>(var) >= nodes_.size() ||
        static_cast<unsigned>(state) >= static_cast<unsigned>(nodes_[var].card)) {
      bad_evidence(var, state);
    }
    if (kind_[var] == kHard && state_[var] == state) return;  // unchanged: nothing to recompute
    kind_[var] = kHard;
    state_[var] = state;
    if (compiled_) {
      write_evidence(var);
      changed(var);
    }
  }
  void set_evidence(const std::string& name, int state) { set_evidence(index(name), state); }
  void set_likelihood(int var, const Eigen::Ref<const Eigen::VectorXd>& likelihood);
  void set_likelihood(const std::string& name, const Eigen::Ref<const Eigen::VectorXd>& likelihood) {
    set_likelihood(index(name), likelihood);
  }
  void clear_evidence();
  void clear_evidence(int var);
  void clear_evidence(const std::string& name) { clear_evidence(index(name)); }
  // -1: none, else the observed state (hard evidence only).
  int evidence_state(int var) const;
  bool has_likelihood(int var) const;  // soft evidence set on var
  Eigen::VectorXd likelihood(int var) const;  // the evidence vector (ones when none)

  // --- queries -------------------------------------------------------------------------------
  // A view into the network's buffer, valid until the evidence or the network changes.
  Eigen::Map<const Eigen::VectorXd> belief(int var);
  Eigen::Map<const Eigen::VectorXd> belief(const std::string& name) { return belief(index(name)); }

  BeliefQuery make_query(int target, const std::vector<int>& observed) const;
  BeliefQuery make_query(const std::string& target, const std::vector<std::string>& observed) const;
  // For each of `rows` evidence rows (states[r * observed.size() + j] is the state of observed[j];
  // -1 leaves it unobserved in that row) writes Bel(target) to out[r * card .. r * card + card).
  // Evidence already set on other variables applies to every row; the network's own evidence is
  // unchanged afterwards (also when a row throws).
  void belief_batch(const BeliefQuery& query, const std::int64_t* states, Eigen::Index rows,
                    double* out);

  // --- import/export ---------------------------------------------------------------------------
  // {"format": "rapidadapt-belief-network", "version": 1, "variables": [{"name", "card",
  //  "parents": [names], "cpt": [[row], ...]}, ...]}; cpt rows as in the matrix form above.
  std::string to_json() const;
  static BeliefNetwork from_json(const std::string& text);  // errors name the offending field
  void save(const std::string& path) const;
  static BeliefNetwork load(const std::string& path);

  // B -> S1..Sn. prior: m entries; cpts[i]: m x card_i. names: n+1 names (B first), or empty for
  // "B", "S1", ..., "Sn".
  static BeliefNetwork naive_bayes(const Eigen::VectorXd& prior, const std::vector<CptMatrix>& cpts,
                                   const std::vector<std::string>& names = {});

 private:
  struct Node {
    std::string name;
    int card = 0;
    std::vector<int> parents;   // edge-insertion order: the CPT's leading axes
    std::vector<int> children;  // edge-insertion order
    CptMatrix cpt;
  };
  // Compiled form, indexed by position in the breadth-first order (per component, from its
  // root), so that the passes walk buf_ and slots_ front to back.
  struct Slot {
    int var = -1, card = 0, parents = 0, children = 0, rows = 1;
    int tree = -1;       // position of the neighbour towards the component root, -1 for a root
    int up_parent = -1;  // the tree neighbour's index among this variable's parents, or -1
    int up_child = -1;   // the tree neighbour's index among this variable's children, or -1
    int down_slot = -1;  // this variable's index among the tree neighbour's children or parents
    int comp = 0;        // component id
    // Offsets into buf_ (the row-major CPT; its transpose only in a naive-Bayes network) and into
    // links_ / ints_.
    Eigen::Index evidence = 0, lambda = 0, pi = 0, bel = 0, row_weight = 0, cpt = 0, cpt_t = 0;
    Eigen::Index links = 0;       // parents, then children: one Link each
    Eigen::Index row_states = 0;  // into ints_: rows x parents (more than three parents only)
  };
  // One edge seen from one end: where its two messages live and the card of the edge's parent.
  // For parent i of X: pi = pi_X(u_i) (into X), lambda = lambda_X(u_i) (out of X). For child j:
  // pi = pi_Yj(x) (out of X), lambda = lambda_Yj(x) (into X).
  struct Link {
    Eigen::Index pi = 0, lambda = 0;
    int card = 0;
  };
  enum EvidenceKind : std::uint8_t { kNone = 0, kHard = 1, kSoft = 2 };

  const Node& node(int var) const {
    if (static_cast<size_t>(var) >= nodes_.size()) bad_index(var);
    return nodes_[var];
  }
  [[noreturn]] void bad_index(int var) const;
  [[noreturn]] void bad_evidence(int var, int state) const;
  void invalidate_structure();
  void ensure_compiled() { if (!compiled_) compile(); }
  void check_cpt(int var) const;
  std::string parents_text(int var) const;
  bool reachable(int from, int to, bool directed) const;  // BFS: only to word a rejected edge
  int find_set(int var);                                   // union-find root of var's component
  void build_schedule();
  void allocate();
  // Copies var's evidence into its lambda_e buffer (ones, one-hot or the soft vector).
  void write_evidence(int var) {
    double* e = buf_.data() + slots_[pos_[var]].evidence;
    const int c = nodes_[var].card;
    switch (kind_[var]) {
      case kNone: for (int i = 0; i < c; ++i) e[i] = 1.0; break;
      case kHard: for (int i = 0; i < c; ++i) e[i] = (i == state_[var]) ? 1.0 : 0.0; break;
      case kSoft: for (int i = 0; i < c; ++i) e[i] = soft_values_[soft_at_[var] + i]; break;
    }
  }
  // var's evidence or CPT changed: its component's downward messages and beliefs are stale, and so
  // is every upward message on the path from var to the root (up_ok_ false propagates upwards, so
  // the walk stops at the first stale one).
  void changed(int var) {
    int y = pos_[var];
    comp_epoch_[slots_[y].comp] = ++clock_;
    while (y >= 0 && up_ok_[y]) {
      up_ok_[y] = 0;
      stale_[stale_count_++] = y;
      y = slots_[y].tree;
    }
  }
  void set_state(int var, EvidenceKind kind, int state);  // unchecked, changed() when it differs
  void check_zero(int x, double total) const;

  // Message passing (belief_network_messages.cpp); x is a position.
  void update_upward();          // every stale upward message, deepest first; roots get Bel
  void send_up(int x);
  void send_down(int x);         // the message from x's tree neighbour into x
  const double* settle(int x);   // Bel at position x, current
  void compute_lambda(int x);
  void compute_pi(int x);
  void compute_row_weights(int x);
  void compute_bel(int x);
  void send_pi(int x, int child_slot);
  void send_lambda(int x, int parent_slot);
  void naive_bayes_root();
  void nested_parents(int x, int skip, const double** msg, int* cards) const;

  // Batches (belief_network_query.cpp).
  void batch_naive_bayes(const BeliefQuery& query, const std::int64_t* states, Eigen::Index rows, double* out);
  void batch_general(const BeliefQuery& query, const std::int64_t* states, Eigen::Index rows, double* out);
  void restore_observed(const BeliefQuery& query);

  std::vector<Node> nodes_;
  int edge_count_ = 0;
  std::unordered_map<std::string, int> by_name_;
  std::vector<int> uf_parent_, uf_size_;  // union-find over variables: one set per component

  // Compiled state.
  bool compiled_ = false;
  bool fast_path_ = true;
  bool naive_bayes_ = false;
  std::uint64_t structure_ = 0;  // unique id of the current structure (BeliefQuery::structure)
  std::vector<Slot> slots_;      // by position
  std::vector<int> pos_;         // variable -> position
  std::vector<Link> links_;
  std::vector<double> buf_;
  std::vector<int> ints_;
  std::vector<char> up_ok_;      // by position: its upward message (a root: its Bel) is current
  std::vector<int> stale_;       // size() entries; the first stale_count_ are the positions whose
  int stale_count_ = 0;          // up_ok_ is false, each once (a fixed size survives a copy)
  std::uint64_t clock_ = 0;      // stamps: comp_epoch_ changes, *_at_ record the epoch used
  std::vector<std::uint64_t> comp_epoch_;        // by component: stamp of its last change
  std::vector<std::uint64_t> down_at_, bel_at_;  // by position
  std::vector<int> path_;        // scratch for settle()
  // Evidence, kept across recompiles: kind, hard state, soft vector (sized at add_variable).
  std::vector<EvidenceKind> kind_;
  std::vector<int> state_;
  std::vector<double> soft_values_;    // every variable's soft vector, one after the other
  std::vector<Eigen::Index> soft_at_;  // var -> where its card entries start in soft_values_
  std::vector<double> scratch_;  // batch: the base product of the fast path
  std::vector<int> saved_;       // batch: evidence kind and state of the observed variables
  std::vector<double> ones_;             // read-only ones, as long as the largest cardinality
  std::vector<Eigen::Index> nb_col_;     // fast path: per variable, its CPT^T's offset in buf_
  std::vector<Eigen::Index> batch_col_;  // batch fast path: per observed sensor, its CPT^T in buf_
  std::vector<int> batch_card_;          // and its cardinality
};

}  // namespace rapidadapt
