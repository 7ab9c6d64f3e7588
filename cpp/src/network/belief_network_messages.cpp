// Pearl's message passing on a polytree (Pearl 1988, sec. 4.3; thesis Eq. 3.2/3.3).
// For X with parents U1..Uk and children Y1..Ym:
//   lambda(x)      = lambda_e(x) * prod_j lambda_Yj(x)
//   pi(x)          = sum_u P(x | u) prod_i pi_X(u_i)
//   Bel(x)         = beta * lambda(x) * pi(x)                                    (Eq. 3.2)
//   pi_Yj(x)       = pi(x) * lambda_e(x) * prod_{k != j} lambda_Yk(x)             (to a child)
//   lambda_X(u_i)  = sum_u [u_i fixed] (sum_x P(x | u) lambda(x)) prod_{k != i} pi_X(u_k)
//                                                                    (to a parent; Eq. 3.3 when k=1)
// Messages are normalised to sum 1 (any scale is allowed) so nothing underflows on long chains.
#include <sstream>
#include <stdexcept>

#include "rapidadapt/network/belief_network.hpp"

namespace rapidadapt {
namespace {

// Scale to sum 1; a zero message stays zero and surfaces as a zero belief at the root.
inline void normalise(double* v, int n) {
  double sum = 0.0;
  for (int i = 0; i < n; ++i) sum += v[i];
  if (sum > 0.0) {
    const double inv = 1.0 / sum;
    for (int i = 0; i < n; ++i) v[i] *= inv;
  }
}

// Up to three parents, the parent configurations are visited by nested loops in C order (the CPT
// row order), each with its parent states: no per-row table lookups. Unused axes have card 1.
constexpr int kNestedParents = 3;

template <class F>
inline void for_each_row(const int* cards, F&& f) {
  int r = 0;
  for (int a = 0; a < cards[0]; ++a) {
    for (int b = 0; b < cards[1]; ++b) {
      for (int c = 0; c < cards[2]; ++c, ++r) f(r, a, b, c);
    }
  }
}

}  // namespace

// Parent pi messages and cardinalities for the nested loops; skip (if >= 0) reads as ones.
void BeliefNetwork::nested_parents(int x, int skip, const double** msg, int* cards) const {
  const Node& n = nodes_[x];
  for (int i = 0; i < kNestedParents; ++i) {
    const bool used = i < static_cast<int>(n.parents.size());
    cards[i] = used ? nodes_[n.parents[i]].card : 1;
    msg[i] = (used && i != skip) ? buf_.data() + edges_[n.parent_edges[i]].pi_msg : ones_.data();
  }
}

void BeliefNetwork::check_zero(int x, double total) const {
  if (total > 0.0 && total <= 1e300) return;
  std::ostringstream s;
  s << "the evidence has probability zero (impossible under the CPTs) in the component of '"
    << nodes_[x].name << "'; evidence set:";
  for (int v = 0; v < size(); ++v) {
    if (kind_[v] == kHard) s << " " << nodes_[v].name << "=" << state_[v];
    if (kind_[v] == kSoft) s << " " << nodes_[v].name << "=<likelihood>";
  }
  s << ". Change or clear the evidence (evidence must have positive probability)";
  throw std::invalid_argument(s.str());
}

void BeliefNetwork::propagate(bool everything) {
  ensure_compiled();
  if (dirty_) {
    root_ready_ = up_ready_ = all_ready_ = false;
    dirty_ = false;
  }
  if (!everything) {
    if (root_ready_) return;
    if (fast_path_ && naive_bayes_) {
      naive_bayes_root();
    } else {
      upward_pass();
      up_ready_ = true;
    }
    root_ready_ = true;
    return;
  }
  if (all_ready_) return;
  if (!up_ready_) upward_pass();
  up_ready_ = root_ready_ = true;
  downward_pass();
  // The root's belief must not depend on which query came first: keep the fast path's value.
  if (fast_path_ && naive_bayes_) naive_bayes_root();
  all_ready_ = true;
}

// Leaves towards the roots: every variable sends to its tree parent, which may be one of its
// parents (a lambda message) or one of its children (a pi message).
void BeliefNetwork::upward_pass() {
  pass_towards(order_.data(), order_up_parent_.data(), order_up_child_.data(),
               static_cast<int>(order_.size()));
}

// One pass over a breadth-first order, backwards; an entry with no tree parent is a root and
// gets its belief.
void BeliefNetwork::pass_towards(const int* order, const int* up_parent, const int* up_child,
                                 int count) {
  for (int i = count - 1; i >= 0; --i) {
    const int x = order[i];
    if (up_parent[i] >= 0) {
      compute_lambda(x);
      compute_row_weights(x);
      send_lambda(x, up_parent[i]);
    } else if (up_child[i] >= 0) {
      compute_pi(x);
      send_pi(x, up_child[i]);
    } else {
      compute_lambda(x);
      compute_pi(x);
      compute_bel(x);
    }
  }
}

// Roots towards the leaves: every message into x is current, so Bel(x) is final, and x sends to
// all its tree children.
void BeliefNetwork::downward_pass() {
  for (int x : order_) {
    const Node& n = nodes_[x];
    compute_lambda(x);
    compute_pi(x);
    compute_bel(x);
    bool weights = false;
    for (size_t i = 0; i < n.parents.size(); ++i) {
      if (slots_[n.parents[i]].tree_parent != x) continue;
      if (!weights) { compute_row_weights(x); weights = true; }
      send_lambda(x, static_cast<int>(i));
    }
    for (size_t j = 0; j < n.children.size(); ++j) {
      if (slots_[n.children[j]].tree_parent == x) send_pi(x, static_cast<int>(j));
    }
  }
}

void BeliefNetwork::compute_lambda(int x) {
  const Node& n = nodes_[x];
  double* lam = buf_.data() + slots_[x].lambda;
  const double* e = buf_.data() + slots_[x].evidence;
  for (int i = 0; i < n.card; ++i) lam[i] = e[i];
  for (int edge : n.child_edges) {
    const double* m = buf_.data() + edges_[edge].lambda_msg;
    for (int i = 0; i < n.card; ++i) lam[i] *= m[i];
  }
}

void BeliefNetwork::compute_pi(int x) {
  const Node& n = nodes_[x];
  const Slots& s = slots_[x];
  double* pi = buf_.data() + s.pi;
  const double* cpt = n.cpt.data();
  const int k = static_cast<int>(n.parents.size());
  if (k == 0) {
    for (int y = 0; y < n.card; ++y) pi[y] = cpt[y];
    return;
  }
  for (int y = 0; y < n.card; ++y) pi[y] = 0.0;
  if (k <= kNestedParents) {
    const double* msg[kNestedParents];
    int cards[kNestedParents];
    nested_parents(x, -1, msg, cards);
    const int c = n.card;
    for_each_row(cards, [&](int r, int a, int b, int d) {
      const double q = msg[0][a] * msg[1][b] * msg[2][d];
      if (q == 0.0) return;
      const double* row = cpt + Eigen::Index(r) * c;
      for (int y = 0; y < c; ++y) pi[y] += q * row[y];
    });
    return;
  }
  const int* states = ints_.data() + s.row_states;
  for (int r = 0; r < s.rows; ++r, states += k) {
    double q = 1.0;
    for (int i = 0; i < k; ++i) q *= buf_[edges_[n.parent_edges[i]].pi_msg + states[i]];
    if (q == 0.0) continue;
    const double* row = cpt + Eigen::Index(r) * n.card;
    for (int y = 0; y < n.card; ++y) pi[y] += q * row[y];
  }
}

// w_r = sum_x P(x | u_r) lambda(x): what x's side says about parent configuration r.
void BeliefNetwork::compute_row_weights(int x) {
  const Node& n = nodes_[x];
  const Slots& s = slots_[x];
  const double* lam = buf_.data() + s.lambda;
  double* w = buf_.data() + s.row_weight;
  const double* cpt = n.cpt.data();
  for (int r = 0; r < s.rows; ++r) {
    const double* row = cpt + Eigen::Index(r) * n.card;
    double sum = 0.0;
    for (int y = 0; y < n.card; ++y) sum += row[y] * lam[y];
    w[r] = sum;
  }
}

void BeliefNetwork::compute_bel(int x) {
  const int c = nodes_[x].card;
  const Slots& s = slots_[x];
  const double* lam = buf_.data() + s.lambda;
  const double* pi = buf_.data() + s.pi;
  double* bel = buf_.data() + s.bel;
  double sum = 0.0;
  for (int i = 0; i < c; ++i) sum += (bel[i] = lam[i] * pi[i]);
  check_zero(x, sum);
  const double inv = 1.0 / sum;
  for (int i = 0; i < c; ++i) bel[i] *= inv;
}

void BeliefNetwork::send_pi(int x, int child_slot) {
  const Node& n = nodes_[x];
  const Slots& s = slots_[x];
  double* out = buf_.data() + edges_[n.child_edges[child_slot]].pi_msg;
  const double* pi = buf_.data() + s.pi;
  const double* e = buf_.data() + s.evidence;
  for (int i = 0; i < n.card; ++i) out[i] = pi[i] * e[i];
  for (size_t j = 0; j < n.child_edges.size(); ++j) {
    if (static_cast<int>(j) == child_slot) continue;
    const double* m = buf_.data() + edges_[n.child_edges[j]].lambda_msg;
    for (int i = 0; i < n.card; ++i) out[i] *= m[i];
  }
  normalise(out, n.card);
}

void BeliefNetwork::send_lambda(int x, int parent_slot) {
  const Node& n = nodes_[x];
  const Slots& s = slots_[x];
  const int k = static_cast<int>(n.parents.size());
  const int cu = nodes_[n.parents[parent_slot]].card;
  double* out = buf_.data() + edges_[n.parent_edges[parent_slot]].lambda_msg;
  const double* w = buf_.data() + s.row_weight;
  if (k == 1) {  // Eq. 3.3: lambda_X(u) = CPT lambda(x)
    for (int u = 0; u < cu; ++u) out[u] = w[u];
    normalise(out, cu);
    return;
  }
  for (int u = 0; u < cu; ++u) out[u] = 0.0;
  if (k <= kNestedParents) {
    const double* msg[kNestedParents];
    int cards[kNestedParents];
    nested_parents(x, parent_slot, msg, cards);
    for_each_row(cards, [&](int r, int a, int b, int d) {
      const int state[kNestedParents] = {a, b, d};
      out[state[parent_slot]] += w[r] * msg[0][a] * msg[1][b] * msg[2][d];
    });
    normalise(out, cu);
    return;
  }
  const int* states = ints_.data() + s.row_states;
  for (int r = 0; r < s.rows; ++r, states += k) {
    double q = w[r];
    for (int i = 0; i < k && q != 0.0; ++i) {
      if (i != parent_slot) q *= buf_[edges_[n.parent_edges[i]].pi_msg + states[i]];
    }
    out[states[parent_slot]] += q;
  }
  normalise(out, cu);
}

namespace {

// bel *= CPT_v^T[state_v] for every hard-evidence sensor v; M is the behavior count when known at
// compile time (0: m), so the thesis' 2-4 behaviors run in registers.
template <int M, class Kind>
void multiply_hard_columns(double* bel, int m_runtime, int n, const Kind* kind, const int* state,
                           const Eigen::Index* col_at, const double* buf) {
  const int m = M > 0 ? M : m_runtime;
  double local[M > 0 ? M : 1];
  double* acc = M > 0 ? local : bel;
  for (int b = 0; M > 0 && b < m; ++b) local[b] = bel[b];
  for (int v = 1; v < n; ++v) {
    if ((v & 15) == 0) normalise(acc, m);  // keeps thousands of sensors from underflowing
    if (static_cast<int>(kind[v]) != 1) continue;  // hard evidence only
    const double* col = buf + col_at[v] + Eigen::Index(state[v]) * m;
    for (int b = 0; b < m; ++b) acc[b] *= col[b];
  }
  for (int b = 0; M > 0 && b < m; ++b) bel[b] = local[b];
}

}  // namespace

// B -> S1..Sn: Bel(B) = beta pi(B) lambda_e(B) prod_i CPT_i lambda_e(S_i); a hard observation
// is one column of CPT_i (stored transposed, so contiguous), an unobserved sensor contributes ones
// (rows sum to 1) and is skipped, a soft one costs a matrix-vector product.
void BeliefNetwork::naive_bayes_root() {
  const int m = nodes_[0].card;
  const int n = size();
  double* buf = buf_.data();
  double* bel = buf + slots_[0].bel;
  const double* prior = nodes_[0].cpt.data();
  const double* e0 = buf + slots_[0].evidence;
  for (int b = 0; b < m; ++b) bel[b] = prior[b] * e0[b];
  const Eigen::Index* col_at = nb_col_.data();
  switch (m) {
    case 2: multiply_hard_columns<2>(bel, m, n, kind_.data(), state_.data(), col_at, buf); break;
    case 3: multiply_hard_columns<3>(bel, m, n, kind_.data(), state_.data(), col_at, buf); break;
    case 4: multiply_hard_columns<4>(bel, m, n, kind_.data(), state_.data(), col_at, buf); break;
    default: multiply_hard_columns<0>(bel, m, n, kind_.data(), state_.data(), col_at, buf); break;
  }
  for (int v = 1; v < n; ++v) {
    if (kind_[v] != kSoft) continue;
    const int c = nodes_[v].card;
    const double* e = buf + slots_[v].evidence;
    const double* cpt = nodes_[v].cpt.data();
    for (int b = 0; b < m; ++b) {
      double sum = 0.0;
      for (int d = 0; d < c; ++d) sum += cpt[Eigen::Index(b) * c + d] * e[d];
      bel[b] *= sum;
    }
    normalise(bel, m);
  }
  double sum = 0.0;
  for (int b = 0; b < m; ++b) sum += bel[b];
  check_zero(0, sum);
  const double inv = 1.0 / sum;
  for (int b = 0; b < m; ++b) bel[b] *= inv;
}

}  // namespace rapidadapt
