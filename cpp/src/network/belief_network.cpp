// Structure, validation and compilation of BeliefNetwork. The message passing itself lives in
// belief_network_messages.cpp, queries in belief_network_query.cpp.
#include "rapidadapt/network/belief_network.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <deque>
#include <utility>
#include <sstream>
#include <stdexcept>

namespace rapidadapt {
namespace {

constexpr double kRowTolerance = 1e-9;
constexpr Eigen::Index kMaxRows = Eigen::Index(1) << 24;  // a CPT beyond this is a mistake

std::string shape_text(const std::vector<int>& shape) {
  std::ostringstream s;
  s << "(";
  for (size_t i = 0; i < shape.size(); ++i) s << (i ? ", " : "") << shape[i];
  s << (shape.size() == 1 ? ",)" : ")");
  return s.str();
}

[[noreturn]] void fail(const std::string& message) { throw std::invalid_argument(message); }

}  // namespace

// Ids are unique across networks, so a query can tell whether it was made for this structure.
void BeliefNetwork::invalidate_structure() {
  static std::atomic<std::uint64_t> next_id{1};
  structure_ = next_id++;
  compiled_ = false;
}

void BeliefNetwork::bad_index(int var) const {
  fail("variable index " + std::to_string(var) + " is out of range: the network has " +
       std::to_string(size()) + " variables (indices 0.." + std::to_string(size() - 1) + ")");
}

void BeliefNetwork::bad_evidence(int var, int state) const {
  const Node& n = node(var);
  fail("state " + std::to_string(state) + " of '" + n.name + "' is out of range; allowed 0.." +
       std::to_string(n.card - 1));
}

int BeliefNetwork::index(const std::string& name) const {
  auto it = by_name_.find(name);
  if (it == by_name_.end()) {
    std::string known;
    for (size_t i = 0; i < nodes_.size() && i < 12; ++i) known += (i ? ", '" : "'") + nodes_[i].name + "'";
    if (nodes_.size() > 12) known += ", ... (" + std::to_string(nodes_.size()) + " in all)";
    fail("unknown variable '" + name + "'; the network has " +
         (known.empty() ? std::string("no variables") : known));
  }
  return it->second;
}

int BeliefNetwork::add_variable(const std::string& name, int card) {
  if (name.empty()) fail("variable name must be a non-empty string");
  if (card < 1 || card > kMaxCard) {
    fail("cardinality of '" + name + "' must be between 1 and " + std::to_string(kMaxCard) +
         ", got " + std::to_string(card));
  }
  if (!by_name_.emplace(name, size()).second) fail("duplicate variable name '" + name + "'; names must be unique");
  Node n;
  n.name = name;
  n.card = card;
  nodes_.push_back(std::move(n));
  kind_.push_back(kNone);
  state_.push_back(-1);
  soft_at_.push_back(static_cast<Eigen::Index>(soft_values_.size()));
  soft_values_.insert(soft_values_.end(), static_cast<std::size_t>(card), 1.0);
  uf_parent_.push_back(size() - 1);
  uf_size_.push_back(1);
  invalidate_structure();
  return size() - 1;
}

// Is `to` reachable from `from`? Along child links only (directed), or along any link. Only used to
// word the error of a rejected edge, so building stays linear.
bool BeliefNetwork::reachable(int from, int to, bool directed) const {
  std::vector<char> seen(size(), 0);
  std::deque<int> todo{from};
  seen[from] = 1;
  while (!todo.empty()) {
    const int x = todo.front();
    todo.pop_front();
    for (const auto* list : {&nodes_[x].children, &nodes_[x].parents}) {
      for (int y : *list) {
        if (y == to) return true;
        if (!seen[y]) { seen[y] = 1; todo.push_back(y); }
      }
      if (directed) break;
    }
  }
  return false;
}

// The union-find root of var's set (path halving; the sets are unions by size): the variables of
// one undirected component share it.
int BeliefNetwork::find_set(int var) {
  while (uf_parent_[var] != var) {
    uf_parent_[var] = uf_parent_[uf_parent_[var]];
    var = uf_parent_[var];
  }
  return var;
}

// Rejects the edge at once if it would close a loop: a polytree stays a forest when directions
// are ignored, so parent and child must not be connected yet. In a forest that also rules out
// every directed cycle; a breadth-first search runs only to say which of the two it would be.
void BeliefNetwork::add_edge(const std::string& parent, const std::string& child) {
  const int p = index(parent), c = index(child);
  if (p == c) fail("edge '" + parent + "' -> '" + child + "' is a self-loop; a variable cannot be its own parent");
  for (int q : nodes_[c].parents) {
    if (q == p) fail("duplicate edge '" + parent + "' -> '" + child + "'");
  }
  int a = find_set(p), b = find_set(c);
  if (a == b) {
    if (reachable(c, p, true)) {
      fail("edge '" + parent + "' -> '" + child + "' would close a directed cycle ('" + child +
           "' is already an ancestor of '" + parent + "'); a belief network must be acyclic");
    }
    fail("edge '" + parent + "' -> '" + child + "' would close an undirected loop ('" + parent +
         "' and '" + child + "' are already connected); message passing needs a polytree (no "
         "loops even when directions are ignored)");
  }
  if (uf_size_[a] < uf_size_[b]) std::swap(a, b);
  uf_parent_[b] = a;
  uf_size_[a] += uf_size_[b];
  ++edge_count_;
  nodes_[p].children.push_back(c);
  nodes_[c].parents.push_back(p);
  invalidate_structure();
}

std::vector<int> BeliefNetwork::cpt_shape(int var) const {
  std::vector<int> shape;
  for (int p : node(var).parents) shape.push_back(nodes_[p].card);
  shape.push_back(nodes_[var].card);
  return shape;
}

const CptMatrix& BeliefNetwork::cpt(int var) const {
  if (!has_cpt(var)) fail("no CPT set for '" + node(var).name + "'");
  return nodes_[var].cpt;
}

// Shape and values of one CPT: the shape must follow the current parents, every row a distribution.
// "A, B": the parents' names in edge order, for error messages.
std::string BeliefNetwork::parents_text(int var) const {
  std::string text;
  for (int p : nodes_[var].parents) text += (text.empty() ? "" : ", ") + nodes_[p].name;
  return text;
}

// The texts are built only for an error: compile() checks every CPT, and building stays linear.
void BeliefNetwork::check_cpt(int var) const {
  const Node& n = nodes_[var];
  if (n.cpt.size() == 0) {
    fail("no CPT set for '" + n.name + "'; expected shape " + shape_text(cpt_shape(var)) +
         (n.parents.empty() ? " (its prior)" : " (parents " + parents_text(var) + ", then the child)"));
  }
  Eigen::Index rows = 1;
  for (int p : n.parents) rows *= nodes_[p].card;
  if (n.cpt.rows() != rows || n.cpt.cols() != n.card) {
    fail("CPT of '" + n.name + "' has " + std::to_string(n.cpt.rows()) + " x " +
         std::to_string(n.cpt.cols()) + " entries; expected shape " + shape_text(cpt_shape(var)) +
         (n.parents.empty() ? "" : " (parents " + parents_text(var) + " in edge order, then the child)"));
  }
  for (Eigen::Index r = 0; r < rows; ++r) {
    double sum = 0.0;
    for (int y = 0; y < n.card; ++y) {
      const double v = n.cpt(r, y);
      if (!std::isfinite(v)) {
        fail("CPT of '" + n.name + "' has a non-finite entry (NaN or inf) in row " +
             std::to_string(r) + "; entries must be finite probabilities");
      }
      if (v < 0.0) {
        fail("CPT of '" + n.name + "' has a negative entry " + std::to_string(v) + " in row " +
             std::to_string(r) + "; entries must be >= 0");
      }
      sum += v;
    }
    if (std::abs(sum - 1.0) > kRowTolerance) {
      std::ostringstream s;
      s.precision(17);
      s << "CPT of '" << n.name << "' row " << r << " sums to " << sum
        << "; every row (one parent configuration) must sum to 1 within 1e-9";
      fail(s.str());
    }
  }
}

void BeliefNetwork::set_cpt(const std::string& name, const CptMatrix& table) {
  const int var = index(name);
  Node& n = nodes_[var];
  CptMatrix old = std::move(n.cpt);
  n.cpt = table;
  try {
    check_cpt(var);
  } catch (...) {
    n.cpt = std::move(old);
    throw;
  }
  if (compiled_) {
    // Same shape as compiled (check_cpt follows the current parents): refresh both copies.
    const Slot& s = slots_[pos_[var]];
    Eigen::Map<CptMatrix>(buf_.data() + s.cpt, s.rows, n.card) = n.cpt;
    if (naive_bayes_) Eigen::Map<CptMatrix>(buf_.data() + s.cpt_t, n.card, s.rows) = n.cpt.transpose();
    changed(var);
  }
}

void BeliefNetwork::set_cpt(const std::string& name, const std::vector<int>& shape,
                            const double* values) {
  const int var = index(name);
  const std::vector<int> expected = cpt_shape(var);
  if (shape != expected) {
    fail("CPT of '" + name + "' has shape " + shape_text(shape) + "; expected " +
         shape_text(expected) +
         (nodes_[var].parents.empty() ? " (its prior)"
                                      : " (parents " + parents_text(var) + " in edge order, then the child)"));
  }
  Eigen::Index rows = 1;
  for (size_t i = 0; i + 1 < shape.size(); ++i) rows *= shape[i];
  set_cpt(name, Eigen::Map<const CptMatrix>(values, rows, shape.back()));
}

void BeliefNetwork::compile() {
  for (int v = 0; v < size(); ++v) {
    Eigen::Index rows = 1;
    for (int p : nodes_[v].parents) {
      rows *= nodes_[p].card;
      if (rows > kMaxRows) fail("CPT of '" + nodes_[v].name + "' would have more than 2^24 rows; too many parent states");
    }
    check_cpt(v);
  }
  build_schedule();
  allocate();
  compiled_ = true;
  // Nothing is current: every position is stale, every component has a fresh epoch.
  up_ok_.assign(size(), 0);
  stale_.resize(size());
  for (int x = 0; x < size(); ++x) stale_[x] = x;
  stale_count_ = size();
  for (auto& e : comp_epoch_) e = ++clock_;
  down_at_.assign(size(), 0);
  bel_at_.assign(size(), 0);
  path_.assign(size(), 0);
}

// Every component is rooted at its lowest-index variable and visited breadth first; positions
// follow that order (component after component), so a variable's tree neighbour always has a
// smaller position and its tree children are adjacent.
void BeliefNetwork::build_schedule() {
  const int n = size();
  slots_.assign(n, Slot{});
  pos_.assign(n, -1);
  int count = 0, comps = 0;
  for (int r = 0; r < n; ++r) {
    if (pos_[r] >= 0) continue;
    pos_[r] = count;
    slots_[count].var = r;
    slots_[count].comp = comps;
    int head = count++;
    while (head < count) {
      const int xp = head++;
      const int x = slots_[xp].var;
      const Node& nx = nodes_[x];
      // A neighbour y not placed yet gets the next position, with x as its tree neighbour.
      const auto place = [&](int y, int up_parent, int up_child, int down_slot) {
        Slot& s = slots_[count];
        s.var = y;
        s.comp = comps;
        s.tree = xp;
        s.up_parent = up_parent;
        s.up_child = up_child;
        s.down_slot = down_slot;
        pos_[y] = count++;
      };
      const auto slot_of = [](const std::vector<int>& list, int v) {
        return static_cast<int>(std::find(list.begin(), list.end(), v) - list.begin());
      };
      for (size_t i = 0; i < nx.parents.size(); ++i) {  // x's parent u: x is u's child
        const int u = nx.parents[i];
        if (pos_[u] < 0) place(u, -1, slot_of(nodes_[u].children, x), static_cast<int>(i));
      }
      for (size_t j = 0; j < nx.children.size(); ++j) {  // x's child y: x is y's parent
        const int y = nx.children[j];
        if (pos_[y] < 0) place(y, slot_of(nodes_[y].parents, x), -1, static_cast<int>(j));
      }
    }
    ++comps;
  }
  comp_epoch_.assign(comps, 0);
  naive_bayes_ = n >= 2 && comps == 1 && nodes_[0].parents.empty() &&
                 static_cast<int>(nodes_[0].children.size()) == n - 1;
  for (int v = 1; naive_bayes_ && v < n; ++v) naive_bayes_ = nodes_[v].children.empty();
}

// One buffer for every number a query touches, in position order: per variable its evidence,
// lambda, pi, Bel, row weights, CPT (row-major; CPT^T too in a naive-Bayes network, for the fast
// path), then the two messages of the edge to its tree neighbour (every edge of a polytree is a
// tree edge: the later end holds it).
void BeliefNetwork::allocate() {
  const int n = size();
  Eigen::Index doubles = 0, ints = 0, links = 0;
  std::vector<Eigen::Index> edge_pi(n, 0), edge_lambda(n, 0);  // by position of the later end
  for (int x = 0; x < n; ++x) {
    Slot& s = slots_[x];
    const Node& nv = nodes_[s.var];
    const int c = nv.card;
    s.card = c;
    s.parents = static_cast<int>(nv.parents.size());
    s.children = static_cast<int>(nv.children.size());
    s.rows = static_cast<int>(nv.cpt.rows());
    s.evidence = doubles; doubles += c;
    s.lambda = doubles; doubles += c;
    s.pi = doubles; doubles += c;
    s.bel = doubles; doubles += c;
    s.row_weight = doubles; doubles += s.rows;
    s.cpt = doubles; doubles += Eigen::Index(s.rows) * c;
    if (naive_bayes_) { s.cpt_t = doubles; doubles += Eigen::Index(s.rows) * c; }  // the fast path's columns
    if (s.tree >= 0) {  // the edge's parent is this variable (up_child) or the tree neighbour
      const int edge_card = s.up_child >= 0 ? c : slots_[s.tree].card;
      edge_pi[x] = doubles; doubles += edge_card;
      edge_lambda[x] = doubles; doubles += edge_card;
    }
    s.links = links; links += s.parents + s.children;
    if (s.parents > 3) { s.row_states = ints; ints += Eigen::Index(s.rows) * s.parents; }
  }
  buf_.assign(doubles, 0.0);
  ints_.assign(ints, 0);
  links_.assign(links, Link{});
  for (int x = 0; x < n; ++x) {
    const Slot& s = slots_[x];
    const Node& nv = nodes_[s.var];
    for (int i = 0; i < s.parents; ++i) {  // edge u -> x: held by the later of the two
      const int u = pos_[nv.parents[i]];
      const int holder = slots_[u].tree == x ? u : x;
      links_[s.links + i] = Link{edge_pi[holder], edge_lambda[holder], slots_[u].card};
    }
    for (int j = 0; j < s.children; ++j) {  // edge x -> y
      const int y = pos_[nv.children[j]];
      const int holder = slots_[y].tree == x ? y : x;
      links_[s.links + s.parents + j] = Link{edge_pi[holder], edge_lambda[holder], s.card};
    }
  }
  scratch_.assign(nodes_.empty() ? 0 : nodes_[0].card, 0.0);
  saved_.assign(2 * nodes_.size(), 0);
  batch_col_.assign(nodes_.size(), 0);
  int max_card = 1;
  for (const Node& nv : nodes_) max_card = std::max(max_card, nv.card);
  ones_.assign(max_card, 1.0);
  nb_col_.assign(nodes_.size(), 0);
  for (int v = 0; v < n; ++v) nb_col_[v] = slots_[pos_[v]].cpt_t;
  batch_card_.assign(nodes_.size(), 0);
  for (int x = 0; x < n; ++x) {
    const Slot& s = slots_[x];
    const Node& nv = nodes_[s.var];
    Eigen::Map<CptMatrix>(buf_.data() + s.cpt, s.rows, s.card) = nv.cpt;
    if (naive_bayes_) Eigen::Map<CptMatrix>(buf_.data() + s.cpt_t, s.card, s.rows) = nv.cpt.transpose();
    // Row r's parent states, first parent slowest (C order).
    const int k = s.parents;
    for (int r = 0; k > 3 && r < s.rows; ++r) {
      int rest = r;
      for (int i = k - 1; i >= 0; --i) {
        const int cp = links_[s.links + i].card;
        ints_[s.row_states + Eigen::Index(r) * k + i] = rest % cp;
        rest /= cp;
      }
    }
    write_evidence(s.var);
  }
}

void BeliefNetwork::set_fast_path(bool on) {
  if (on == fast_path_) return;
  fast_path_ = on;
  if (compiled_ && naive_bayes_) changed(0);  // the root's belief is recomputed the other way
}

// --- evidence ----------------------------------------------------------------------------------

void BeliefNetwork::set_likelihood(int var, const Eigen::Ref<const Eigen::VectorXd>& likelihood) {
  const Node& n = node(var);
  const int card = n.card;
  auto fail_here = [&](const std::string& what) { fail("likelihood of '" + n.name + "' " + what); };
  if (likelihood.size() != card) {
    fail_here("has " + std::to_string(likelihood.size()) + " entries; expected " + std::to_string(card) + " (one per state)");
  }
  double sum = 0.0;
  for (Eigen::Index i = 0; i < likelihood.size(); ++i) {
    if (!std::isfinite(likelihood[i])) fail_here("has a non-finite entry (NaN or inf); entries must be finite and >= 0");
    if (likelihood[i] < 0.0) fail_here("has a negative entry; entries must be >= 0");
    sum += likelihood[i];
  }
  if (!(sum > 0.0)) fail_here("is all zero; at least one state must be possible");
  Eigen::Map<Eigen::VectorXd>(soft_values_.data() + soft_at_[var], card) = likelihood;
  kind_[var] = kSoft;
  state_[var] = -1;
  if (compiled_) {
    write_evidence(var);
    changed(var);
  }
}

// A new evidence kind without the range checks (the batch's rows; kSoft: back to the vector kept
// in soft_values_), marked changed only when it differs.
void BeliefNetwork::set_state(int var, EvidenceKind kind, int state) {
  if (kind == kNone) state = -1;
  if (kind_[var] == kind && state_[var] == state) return;
  kind_[var] = kind;
  state_[var] = state;
  if (compiled_) {
    write_evidence(var);
    changed(var);
  }
}

void BeliefNetwork::clear_evidence(int var) {
  node(var);
  set_state(var, kNone, -1);
}

void BeliefNetwork::clear_evidence() {
  for (int v = 0; v < size(); ++v) clear_evidence(v);
}

int BeliefNetwork::evidence_state(int var) const {
  node(var);
  return kind_[var] == kHard ? state_[var] : -1;
}

bool BeliefNetwork::has_likelihood(int var) const {
  node(var);
  return kind_[var] == kSoft;
}

Eigen::VectorXd BeliefNetwork::likelihood(int var) const {
  const Node& n = node(var);
  if (kind_[var] == kSoft) return Eigen::Map<const Eigen::VectorXd>(soft_values_.data() + soft_at_[var], n.card);
  if (kind_[var] == kHard) return Eigen::VectorXd::Unit(n.card, state_[var]);
  return Eigen::VectorXd::Ones(n.card);
}

bool BeliefNetwork::is_naive_bayes() {
  ensure_compiled();
  return naive_bayes_;
}

}  // namespace rapidadapt
