// Queries: one belief, and a batch of evidence rows for one pattern of observed variables.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "rapidadapt/network/belief_network.hpp"

namespace rapidadapt {

Eigen::Map<const Eigen::VectorXd> BeliefNetwork::belief(int var) {
  const Node& n = node(var);
  ensure_compiled();
  propagate(slots_[var].tree_parent >= 0);  // a component root needs the upward pass only
  return Eigen::Map<const Eigen::VectorXd>(buf_.data() + slots_[var].bel, n.card);
}

BeliefQuery BeliefNetwork::make_query(int target, const std::vector<int>& observed) const {
  node(target);
  std::vector<char> seen(size(), 0);
  for (int v : observed) {
    node(v);
    if (seen[v]) throw std::invalid_argument("variable '" + nodes_[v].name + "' is listed twice in the observed variables; list each once");
    seen[v] = 1;
  }
  BeliefQuery q;
  q.target = target;
  q.observed = observed;
  q.structure = structure_;
  // Breadth first from the target over its component.
  std::vector<char> in(size(), 0);
  q.order.push_back(target);
  q.up_parent.push_back(-1);
  q.up_child.push_back(-1);
  in[target] = 1;
  for (size_t head = 0; head < q.order.size(); ++head) {
    const int x = q.order[head];
    const Node& nx = nodes_[x];
    for (size_t i = 0; i < nx.parents.size(); ++i) {  // x's parent p: x is p's child
      const int p = nx.parents[i];
      if (in[p]) continue;
      in[p] = 1;
      q.order.push_back(p);
      const auto& pc = nodes_[p].children;
      q.up_parent.push_back(-1);
      q.up_child.push_back(static_cast<int>(std::find(pc.begin(), pc.end(), x) - pc.begin()));
    }
    for (size_t j = 0; j < nx.children.size(); ++j) {  // x's child c: x is c's parent
      const int c = nx.children[j];
      if (in[c]) continue;
      in[c] = 1;
      q.order.push_back(c);
      const auto& cp = nodes_[c].parents;
      q.up_parent.push_back(static_cast<int>(std::find(cp.begin(), cp.end(), x) - cp.begin()));
      q.up_child.push_back(-1);
    }
  }
  q.local = true;
  for (int v : observed) q.local = q.local && in[v];
  return q;
}

BeliefQuery BeliefNetwork::make_query(const std::string& target,
                                      const std::vector<std::string>& observed) const {
  std::vector<int> ids;
  ids.reserve(observed.size());
  for (const std::string& name : observed) ids.push_back(index(name));
  return make_query(index(target), ids);
}

namespace {

[[noreturn]] void bad_state(Eigen::Index row, std::int64_t state, const std::string& name, int card) {
  throw std::invalid_argument("evidence row " + std::to_string(row) + ": state " +
                              std::to_string(state) + " of '" + name + "' is out of range; allowed 0.." +
                              std::to_string(card - 1) + ", or -1 for unobserved");
}

// The naive-Bayes batch: Bel(B) = base * prod_j CPT_j^T[s_j], normalised, row by row. M is the
// behavior count when known at compile time (0: use m). Returns the first bad row, if any.
struct NbRows {
  const double* base;
  const std::int64_t* states;
  Eigen::Index rows;
  int k;
  const Eigen::Index* col_at;  // per observed sensor: its transposed CPT's offset in buf
  const int* card_of;
  const double* buf;
  double* out;
};
struct Failure {
  Eigen::Index row = -1;
  int column = -1;  // -1 with row >= 0: probability zero
};

// The row again in log space, for a product that underflowed between two rescalings (single
// factors below 1e-208). False when the evidence really has probability zero.
bool log_space_row(const NbRows& job, Eigen::Index r, int m, double* out) {
  const std::int64_t* row = job.states + r * job.k;
  double best = -std::numeric_limits<double>::infinity();
  for (int b = 0; b < m; ++b) {
    double log_p = std::log(job.base[b]);
    for (int j = 0; j < job.k && log_p > -std::numeric_limits<double>::infinity(); ++j) {
      if (row[j] == -1) continue;
      log_p += std::log(job.buf[job.col_at[j] + row[j] * m + b]);
    }
    out[b] = log_p;
    best = std::max(best, log_p);
  }
  if (!(best > -std::numeric_limits<double>::infinity())) return false;
  double sum = 0.0;
  for (int b = 0; b < m; ++b) sum += (out[b] = std::exp(out[b] - best));
  for (int b = 0; b < m; ++b) out[b] /= sum;
  return true;
}

template <int M>
Failure naive_bayes_rows(const NbRows& job, int m_runtime) {
  const int m = M > 0 ? M : m_runtime;
  constexpr int kLocal = M > 0 ? M : 64;
  double acc[kLocal];
  for (Eigen::Index r = 0; r < job.rows; ++r) {
    const std::int64_t* row = job.states + r * job.k;
    double* out = job.out + r * m;
    double* a = (M > 0 || m <= 64) ? acc : out;
    for (int b = 0; b < m; ++b) a[b] = job.base[b];
    for (int j = 0; j < job.k; ++j) {
      const std::int64_t s = row[j];
      if (static_cast<std::uint64_t>(s) >= static_cast<std::uint64_t>(job.card_of[j])) {
        if (s == -1) continue;
        return Failure{r, j};
      }
      const double* col = job.buf + job.col_at[j] + s * m;
      double largest = 0.0;
      for (int b = 0; b < m; ++b) {
        a[b] *= col[b];
        largest = std::max(largest, a[b]);
      }
      // Rescale long before the product underflows (thousands of sensors): Bel is normalised at
      // the end, so a common factor changes nothing.
      if (largest > 0.0 && largest < 1e-100) {
        const double up = 1.0 / largest;
        for (int b = 0; b < m; ++b) a[b] *= up;
      }
    }
    double sum = 0.0;
    for (int b = 0; b < m; ++b) sum += a[b];
    if (!(sum > 0.0) && !log_space_row(job, r, m, out)) return Failure{r, -1};
    if (!(sum > 0.0)) continue;  // out holds the log-space answer
    const double inv = 1.0 / sum;
    for (int b = 0; b < m; ++b) out[b] = a[b] * inv;
  }
  return Failure{};
}

}  // namespace

void BeliefNetwork::belief_batch(const BeliefQuery& query, const std::int64_t* states,
                                 Eigen::Index rows, double* out) {
  // The network may have changed since the query was made (no allocation: indices only).
  node(query.target);
  for (int v : query.observed) node(v);
  ensure_compiled();
  bool fast = fast_path_ && naive_bayes_ && query.target == 0;
  for (int v : query.observed) fast = fast && v != 0;
  // Park the observed variables' own evidence; restore it whatever happens.
  const int k = static_cast<int>(query.observed.size());
  for (int j = 0; j < k; ++j) {
    saved_[2 * j] = kind_[query.observed[j]];
    saved_[2 * j + 1] = state_[query.observed[j]];
  }
  try {
    if (fast) batch_naive_bayes(query, states, rows, out);
    else batch_general(query, states, rows, out);
  } catch (...) {
    restore_observed(query);
    throw;
  }
  restore_observed(query);
}

void BeliefNetwork::restore_observed(const BeliefQuery& query) {
  for (size_t j = 0; j < query.observed.size(); ++j) {
    const int v = query.observed[j];
    kind_[v] = static_cast<EvidenceKind>(saved_[2 * j]);
    state_[v] = saved_[2 * j + 1];
    write_evidence(v);
  }
  dirty_ = true;
}

// Bel(B) over the unobserved part once, then one CPT column per observed sensor and row.
void BeliefNetwork::batch_naive_bayes(const BeliefQuery& query, const std::int64_t* states,
                                      Eigen::Index rows, double* out) {
  const int k = static_cast<int>(query.observed.size());
  const int m = nodes_[0].card;
  for (int v : query.observed) kind_[v] = kNone;
  dirty_ = true;
  naive_bayes_root();
  for (int j = 0; j < k; ++j) {
    batch_col_[j] = slots_[query.observed[j]].cpt_t;
    batch_card_[j] = nodes_[query.observed[j]].card;
  }
  const NbRows job{buf_.data() + slots_[0].bel, states, rows, k, batch_col_.data(),
                   batch_card_.data(), buf_.data(), out};
  Failure f;
  switch (m) {  // the behavior counts of the thesis get unrolled loops
    case 2: f = naive_bayes_rows<2>(job, m); break;
    case 3: f = naive_bayes_rows<3>(job, m); break;
    case 4: f = naive_bayes_rows<4>(job, m); break;
    default: f = naive_bayes_rows<0>(job, m); break;
  }
  if (f.row >= 0 && f.column >= 0) {
    const int v = query.observed[f.column];
    bad_state(f.row, states[f.row * k + f.column], nodes_[v].name, nodes_[v].card);
  }
  if (f.row >= 0) {
    throw std::invalid_argument("evidence row " + std::to_string(f.row) +
                                " has probability zero (impossible under the CPTs); "
                                "evidence must have positive probability");
  }
}

// Any network: set the row's hard evidence, propagate, copy Bel(target). When the query's own
// schedule fits, a row is one pass towards the target over its component; the other components'
// evidence does not change in the batch, so their probability is checked once, up front.
void BeliefNetwork::batch_general(const BeliefQuery& query, const std::int64_t* states,
                                  Eigen::Index rows, double* out) {
  const int k = static_cast<int>(query.observed.size());
  const int card = nodes_[query.target].card;
  const bool everything = slots_[query.target].tree_parent >= 0;
  const bool own = query.local && query.structure == structure_ && !query.order.empty();
  if (own && roots_.size() > 1) {
    for (int v : query.observed) {
      kind_[v] = kNone;
      write_evidence(v);
    }
    dirty_ = true;
    propagate(false);  // impossible without the rows' evidence: impossible with it too
  }
  for (Eigen::Index r = 0; r < rows; ++r) {
    const std::int64_t* row = states + r * k;
    for (int j = 0; j < k; ++j) {
      const int v = query.observed[j];
      const std::int64_t s = row[j];
      if (s < -1 || s >= nodes_[v].card) bad_state(r, s, nodes_[v].name, nodes_[v].card);
      kind_[v] = s < 0 ? kNone : kHard;
      state_[v] = static_cast<int>(s);
      write_evidence(v);
    }
    dirty_ = true;
    try {
      if (own) {
        pass_towards(query.order.data(), query.up_parent.data(), query.up_child.data(),
                     static_cast<int>(query.order.size()));
      } else {
        propagate(everything);
      }
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("evidence row " + std::to_string(r) + ": " + e.what());
    }
    const double* bel = buf_.data() + slots_[query.target].bel;
    for (int i = 0; i < card; ++i) out[r * card + i] = bel[i];
  }
}

}  // namespace rapidadapt
