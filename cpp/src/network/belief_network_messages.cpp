// Pearl's message passing on a polytree (Pearl 1988, sec. 4.3; thesis Eq. 3.2/3.3).
// For X with parents U1..Uk and children Y1..Ym:
//   lambda(x)      = lambda_e(x) * prod_j lambda_Yj(x)
//   pi(x)          = sum_u P(x | u) prod_i pi_X(u_i)
//   Bel(x)         = beta * lambda(x) * pi(x)                                    (Eq. 3.2)
//   pi_Yj(x)       = pi(x) * lambda_e(x) * prod_{k != j} lambda_Yk(x)             (to a child)
//   lambda_X(u_i)  = sum_u [u_i fixed] (sum_x P(x | u) lambda(x)) prod_{k != i} pi_X(u_k)
//                                                                    (to a parent; Eq. 3.3 when k=1)
// Messages are normalised to sum 1 (any scale is allowed) so nothing underflows on long chains.
#include <algorithm>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <type_traits>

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

// A variable's cardinality as a compile-time constant where it is 2, 3 or 4 (the loops over its
// states then unroll), else at run time: with_card(c, f) calls f(C) with C convertible to int.
// The sums run in the same order either way, so the results are bit-identical.
struct RuntimeCard {
  int value;
  constexpr operator int() const { return value; }
};
template <class F>
inline void with_card(int c, F&& f) {
  switch (c) {
    case 2: f(std::integral_constant<int, 2>{}); break;
    case 3: f(std::integral_constant<int, 3>{}); break;
    case 4: f(std::integral_constant<int, 4>{}); break;
    default: f(RuntimeCard{c});
  }
}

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
  const Slot& s = slots_[x];
  const Link* in = links_.data() + s.links;
  for (int i = 0; i < kNestedParents; ++i) {
    const bool used = i < s.parents;
    cards[i] = used ? in[i].card : 1;
    msg[i] = (used && i != skip) ? buf_.data() + in[i].pi : ones_.data();
  }
}

void BeliefNetwork::check_zero(int x, double total) const {
  if (total > 0.0 && total <= 1e300) return;
  std::ostringstream s;
  s << "the evidence has probability zero (impossible under the CPTs) in the component of '"
    << nodes_[slots_[x].var].name << "'; evidence set:";
  for (int v = 0; v < size(); ++v) {
    if (kind_[v] == kHard) s << " " << nodes_[v].name << "=" << state_[v];
    if (kind_[v] == kSoft) s << " " << nodes_[v].name << "=<likelihood>";
  }
  s << ". Change or clear the evidence (evidence must have positive probability)";
  throw std::invalid_argument(s.str());
}

// x sends towards its component root: a lambda message when the tree neighbour is one of its
// parents, a pi message when it is one of its children; a root gets its belief instead (and, in a
// naive-Bayes network with the fast path on, the fast path's value, so that the root's belief
// does not depend on which query came first).
void BeliefNetwork::send_up(int x) {
  const Slot& s = slots_[x];
  if (s.up_parent >= 0) {
    compute_lambda(x);
    compute_row_weights(x);
    send_lambda(x, s.up_parent);
  } else if (s.up_child >= 0) {
    compute_pi(x);
    send_pi(x, s.up_child);
  } else {
    compute_lambda(x);
    compute_pi(x);
    compute_bel(x);
    if (x == 0 && fast_path_ && naive_bayes_) naive_bayes_root();
    bel_at_[x] = comp_epoch_[s.comp];
  }
}

// Recomputes every stale upward message, deepest position first (a tree neighbour has a smaller
// position), so each one reads current messages only. Many stale positions (after compile): one
// sweep over all positions instead of sorting them. A root whose evidence has probability zero
// throws; what was recomputed before stays current, the rest stays stale.
void BeliefNetwork::update_upward() {
  if (stale_count_ == 0) return;
  int* stale = stale_.data();
  const bool sweep = stale_count_ * 8 >= size();
  try {
    if (sweep) {
      for (int x = size() - 1; x >= 0; --x) {
        if (up_ok_[x]) continue;
        send_up(x);
        up_ok_[x] = 1;
      }
    } else {
      std::sort(stale, stale + stale_count_, std::greater<int>());
      for (int i = 0; i < stale_count_; ++i) {
        send_up(stale[i]);
        up_ok_[stale[i]] = 1;
      }
    }
  } catch (...) {
    // Keep exactly the positions that are still stale.
    int kept = 0;
    if (sweep) {
      for (int x = 0; x < size(); ++x) if (!up_ok_[x]) stale[kept++] = x;
    } else {
      for (int i = 0; i < stale_count_; ++i) if (!up_ok_[stale[i]]) stale[kept++] = stale[i];
    }
    stale_count_ = kept;
    throw;
  }
  stale_count_ = 0;
}

// The message from x's tree neighbour t into x. Every other message into t is current: the
// upward ones from update_upward, the one from t's own tree neighbour by settle's walk.
void BeliefNetwork::send_down(int x) {
  const Slot& s = slots_[x];
  const int t = s.tree;
  if (s.up_parent >= 0) {  // t is x's parent: pi_x(t)
    compute_pi(t);
    send_pi(t, s.down_slot);
  } else {                 // t is x's child: lambda_t(x)
    compute_lambda(t);
    compute_row_weights(t);
    send_lambda(t, s.down_slot);
  }
}

// Bel at position x: the stale upward messages of every component (which also checks each
// changed component's evidence), then the downward messages on the path from the nearest current
// one (or the root) to x, then x's belief. Nothing is recomputed that is still current.
const double* BeliefNetwork::settle(int x) {
  update_upward();
  const Slot& s = slots_[x];
  const std::uint64_t epoch = comp_epoch_[s.comp];
  if (bel_at_[x] != epoch) {
    int len = 0;
    for (int y = x; slots_[y].tree >= 0 && down_at_[y] != epoch; y = slots_[y].tree) path_[len++] = y;
    for (int i = len - 1; i >= 0; --i) {
      send_down(path_[i]);
      down_at_[path_[i]] = epoch;
    }
    compute_lambda(x);
    compute_pi(x);
    compute_bel(x);
    bel_at_[x] = epoch;
  }
  return buf_.data() + s.bel;
}

void BeliefNetwork::compute_lambda(int x) {
  const Slot& s = slots_[x];
  double* lam = buf_.data() + s.lambda;
  const double* e = buf_.data() + s.evidence;
  const Link* out = links_.data() + s.links + s.parents;
  with_card(s.card, [&](auto c) {
    for (int i = 0; i < int(c); ++i) lam[i] = e[i];
    for (int j = 0; j < s.children; ++j) {
      const double* m = buf_.data() + out[j].lambda;
      for (int i = 0; i < int(c); ++i) lam[i] *= m[i];
    }
  });
}

void BeliefNetwork::compute_pi(int x) {
  const Slot& s = slots_[x];
  double* pi = buf_.data() + s.pi;
  const double* cpt = buf_.data() + s.cpt;
  const int k = s.parents;
  with_card(s.card, [&](auto c) {
    if (k == 0) {
      for (int y = 0; y < int(c); ++y) pi[y] = cpt[y];
      return;
    }
    for (int y = 0; y < int(c); ++y) pi[y] = 0.0;
    if (k <= kNestedParents) {
      const double* msg[kNestedParents];
      int cards[kNestedParents];
      nested_parents(x, -1, msg, cards);
      for_each_row(cards, [&](int r, int a, int b, int d) {
        const double q = msg[0][a] * msg[1][b] * msg[2][d];
        if (q == 0.0) return;
        const double* row = cpt + Eigen::Index(r) * int(c);
        for (int y = 0; y < int(c); ++y) pi[y] += q * row[y];
      });
      return;
    }
    const Link* in = links_.data() + s.links;
    const int* states = ints_.data() + s.row_states;
    for (int r = 0; r < s.rows; ++r, states += k) {
      double q = 1.0;
      for (int i = 0; i < k; ++i) q *= buf_[in[i].pi + states[i]];
      if (q == 0.0) continue;
      const double* row = cpt + Eigen::Index(r) * int(c);
      for (int y = 0; y < int(c); ++y) pi[y] += q * row[y];
    }
  });
}

// w_r = sum_x P(x | u_r) lambda(x): what x's side says about parent configuration r.
void BeliefNetwork::compute_row_weights(int x) {
  const Slot& s = slots_[x];
  const double* lam = buf_.data() + s.lambda;
  double* w = buf_.data() + s.row_weight;
  const double* cpt = buf_.data() + s.cpt;
  with_card(s.card, [&](auto c) {
    for (int r = 0; r < s.rows; ++r) {
      const double* row = cpt + Eigen::Index(r) * int(c);
      double sum = 0.0;
      for (int y = 0; y < int(c); ++y) sum += row[y] * lam[y];
      w[r] = sum;
    }
  });
}

void BeliefNetwork::compute_bel(int x) {
  const Slot& s = slots_[x];
  const int c = s.card;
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
  const Slot& s = slots_[x];
  const Link* out = links_.data() + s.links + s.parents;
  double* msg = buf_.data() + out[child_slot].pi;
  const double* pi = buf_.data() + s.pi;
  const double* e = buf_.data() + s.evidence;
  with_card(s.card, [&](auto c) {
    for (int i = 0; i < int(c); ++i) msg[i] = pi[i] * e[i];
    for (int j = 0; j < s.children; ++j) {
      if (j == child_slot) continue;
      const double* m = buf_.data() + out[j].lambda;
      for (int i = 0; i < int(c); ++i) msg[i] *= m[i];
    }
    normalise(msg, int(c));
  });
}

void BeliefNetwork::send_lambda(int x, int parent_slot) {
  const Slot& s = slots_[x];
  const int k = s.parents;
  const Link* in = links_.data() + s.links;
  const int cu = in[parent_slot].card;
  double* out = buf_.data() + in[parent_slot].lambda;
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
      if (i != parent_slot) q *= buf_[in[i].pi + states[i]];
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
  double* bel = buf + slots_[0].bel;  // variable 0 is at position 0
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
    const double* e = buf + slots_[pos_[v]].evidence;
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
