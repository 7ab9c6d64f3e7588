// Queries: one belief, and a batch of evidence rows for one pattern of observed variables.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "rapidadapt/network/belief_network.hpp"

namespace rapidadapt {

Eigen::Map<const Eigen::VectorXd> BeliefNetwork::belief(int var) {
  const Node& n = node(var);
  ensure_compiled();
  if (var == 0 && fast_path_ && naive_bayes_) {  // variable 0 is at position 0
    if (bel_at_[0] != comp_epoch_[0]) {
      naive_bayes_root();
      bel_at_[0] = comp_epoch_[0];
    }
    return Eigen::Map<const Eigen::VectorXd>(buf_.data() + slots_[0].bel, n.card);
  }
  return Eigen::Map<const Eigen::VectorXd>(settle(pos_[var]), n.card);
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

// The naive-Bayes batch: Bel(B) = base * prod_j CPT_j^T[s_j], normalised, row by row.
//
// Cost per row is k column loads and k * m multiplies, linear in m (design.md §4.8). The product
// stays in probability space and is rescaled only every `chunk` sensors, by an exact power of two
// (no rounding: the rescaling changes no digit). `chunk` is chosen per batch from the smallest
// positive entry 2^e of the observed columns: after a rescaling the largest entry is in [1, 2), and
// `chunk` factors of at least 2^e keep it above 2^-1000, a normal double. m = 2..16 are unrolled at
// compile time (M); any larger m (M = 0) runs over blocks of 8 behaviors held in registers across
// a chunk's sensors. A row whose product still vanished (a zero factor on its best behavior, or
// behaviors more than ~2^1000 apart) is redone in log space.
struct NbRows {
  const double* base;  // Bel(B) over the unobserved part, scaled so its largest entry is in [1, 2)
  const std::int64_t* states;
  Eigen::Index rows;
  int k;
  int chunk;                   // sensors between two rescalings, >= 1
  const Eigen::Index* col_at;  // per observed sensor: its transposed CPT's offset in buf
  const int* card_of;
  const double* buf;
  double* out;
};
struct Failure {
  Eigen::Index row = -1;
  int column = -1;  // -1 with row >= 0: probability zero
};

// The binary exponent e of a positive normal v (v = f 2^e, f in [1, 2)), and 2^e for normal e.
inline int exponent_of(double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return static_cast<int>((bits >> 52) & 0x7ff) - 1023;
}
inline double power_of_two(int e) {
  const std::uint64_t bits = static_cast<std::uint64_t>(e + 1023) << 52;
  double v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

// Multiplies a[0..m) by 2^-e so that its largest entry lands in [1, 2): exact. False when every
// entry is zero (or the largest is subnormal: left to the log-space redo).
inline bool rescale(double* a, int m) {
  double largest = 0.0;
  for (int b = 0; b < m; ++b) largest = std::max(largest, a[b]);
  if (!(largest >= std::numeric_limits<double>::min())) return false;
  const double up = power_of_two(-exponent_of(largest));
  for (int b = 0; b < m; ++b) a[b] *= up;
  return true;
}

// The row again in log space, for a product that vanished on the way. False when the evidence
// really has probability zero.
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

// a[0..W) *= CPT_j^T[s_j][b0 .. b0 + W) for the sensors j in [begin, end) of a row whose states
// are already checked: one block of behaviors of a large m, held in registers across the sensors.
template <int W>
void multiply_block(double* a, int b0, int m, int begin, int end, const std::int64_t* row,
                    const Eigen::Index* col_at, const double* buf) {
  using Block = Eigen::Array<double, W, 1>;
  Block acc = Eigen::Map<const Block>(a);
  for (int j = begin; j < end; ++j) {
    if (row[j] == -1) continue;
    acc *= Eigen::Map<const Block>(buf + col_at[j] + row[j] * m + b0);
  }
  Eigen::Map<Block> back(a);
  back = acc;
}

// Any m above the unrolled ones: blocks of kBlock behaviors, the last one narrower.
constexpr int kBlock = 8;
using BlockFn = void (*)(double*, int, int, int, int, const std::int64_t*, const Eigen::Index*, const double*);
constexpr BlockFn kBlocks[kBlock + 1] = {nullptr,           multiply_block<1>, multiply_block<2>,
                                         multiply_block<3>, multiply_block<4>, multiply_block<5>,
                                         multiply_block<6>, multiply_block<7>, multiply_block<8>};

template <int M>
Failure naive_bayes_rows(const NbRows& job, int m_runtime) {
  const int m = M > 0 ? M : m_runtime;
  double acc[M > 0 ? M : 1];
  // Locals, so that the sensor loop keeps them in registers.
  const int k = job.k, chunk = job.chunk;
  const Eigen::Index* const col_at = job.col_at;
  const int* const card_of = job.card_of;
  const double* const buf = job.buf;
  for (Eigen::Index r = 0; r < job.rows; ++r) {
    const std::int64_t* row = job.states + r * k;
    double* out = job.out + r * m;
    double* a = M > 0 ? acc : out;  // a large m accumulates in the row's own output
    for (int b = 0; b < m; ++b) a[b] = job.base[b];
    bool alive = true;
    for (int j = 0; j < k;) {
      const int end = std::min(k, j + chunk);
      if constexpr (M > 0) {
        for (; j < end; ++j) {
          const std::int64_t s = row[j];
          if (static_cast<std::uint64_t>(s) >= static_cast<std::uint64_t>(card_of[j])) {
            if (s == -1) continue;
            return Failure{r, j};
          }
          const double* col = buf + col_at[j] + s * m;
          for (int b = 0; b < m; ++b) a[b] *= col[b];
        }
      } else {
        for (int i = j; i < end; ++i) {
          const std::int64_t s = row[i];
          if (s != -1 && static_cast<std::uint64_t>(s) >= static_cast<std::uint64_t>(card_of[i])) return Failure{r, i};
        }
        for (int b0 = 0; b0 < m; b0 += kBlock) {
          kBlocks[std::min(kBlock, m - b0)](a + b0, b0, m, j, end, row, col_at, buf);
        }
        j = end;
      }
      if (j < k && !(alive = rescale(a, m))) break;
    }
    double sum = 0.0;
    for (int b = 0; b < m; ++b) sum += a[b];
    if (!alive || !(sum >= std::numeric_limits<double>::min())) {
      // Finish the row's checks first: a bad state is reported before "probability zero".
      for (int j = 0; j < k; ++j) {
        const std::int64_t s = row[j];
        if (s != -1 && static_cast<std::uint64_t>(s) >= static_cast<std::uint64_t>(card_of[j])) return Failure{r, j};
      }
      if (!log_space_row(job, r, m, out)) return Failure{r, -1};
      continue;
    }
    const double inv = 1.0 / sum;
    for (int b = 0; b < m; ++b) out[b] = a[b] * inv;
  }
  return Failure{};
}

// Sensors between two rescalings for columns whose smallest positive entry is >= 2^smallest_exponent.
int rescale_interval(int smallest_exponent) {
  const int e = std::max(1, -smallest_exponent + 1);
  return std::max(1, std::min(1 << 20, 1000 / e));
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

// Only the variables whose evidence differs are marked changed; soft evidence is untouched by a
// batch (a row sets hard evidence or none), so its vector is still in soft_values_.
void BeliefNetwork::restore_observed(const BeliefQuery& query) {
  for (size_t j = 0; j < query.observed.size(); ++j) {
    const int v = query.observed[j];
    set_state(v, static_cast<EvidenceKind>(saved_[2 * j]), saved_[2 * j + 1]);
  }
}

// Bel(B) over the unobserved part once, then one CPT column per observed sensor and row.
void BeliefNetwork::batch_naive_bayes(const BeliefQuery& query, const std::int64_t* states,
                                      Eigen::Index rows, double* out) {
  const int k = static_cast<int>(query.observed.size());
  const int m = nodes_[0].card;
  for (int v : query.observed) set_state(v, kNone, -1);
  naive_bayes_root();
  // The smallest positive entry of the columns the rows can pick sets the rescaling interval.
  int smallest = 0;
  for (int j = 0; j < k; ++j) {
    const int v = query.observed[j];
    batch_col_[j] = slots_[pos_[v]].cpt_t;
    batch_card_[j] = nodes_[v].card;
    const double* col = buf_.data() + batch_col_[j];
    for (Eigen::Index i = 0, n = Eigen::Index(batch_card_[j]) * m; i < n; ++i) {
      if (col[i] > 0.0) smallest = std::min(smallest, col[i] >= std::numeric_limits<double>::min() ? exponent_of(col[i]) : -1075);
    }
  }
  // The base, scaled exactly so that its largest entry is in [1, 2) (a zero base: every row is
  // redone in log space and found impossible).
  double* base = scratch_.data();
  std::copy(buf_.data() + slots_[0].bel, buf_.data() + slots_[0].bel + m, base);
  rescale(base, m);
  const NbRows job{base, states, rows, k, rescale_interval(smallest), batch_col_.data(),
                   batch_card_.data(), buf_.data(), out};
  Failure f;
  switch (m) {  // small behavior counts get unrolled loops; any other m the same loop at run time
    case 2: f = naive_bayes_rows<2>(job, m); break;
    case 3: f = naive_bayes_rows<3>(job, m); break;
    case 4: f = naive_bayes_rows<4>(job, m); break;
    case 5: f = naive_bayes_rows<5>(job, m); break;
    case 6: f = naive_bayes_rows<6>(job, m); break;
    case 7: f = naive_bayes_rows<7>(job, m); break;
    case 8: f = naive_bayes_rows<8>(job, m); break;
    case 9: f = naive_bayes_rows<9>(job, m); break;
    case 10: f = naive_bayes_rows<10>(job, m); break;
    case 11: f = naive_bayes_rows<11>(job, m); break;
    case 12: f = naive_bayes_rows<12>(job, m); break;
    case 13: f = naive_bayes_rows<13>(job, m); break;
    case 14: f = naive_bayes_rows<14>(job, m); break;
    case 15: f = naive_bayes_rows<15>(job, m); break;
    case 16: f = naive_bayes_rows<16>(job, m); break;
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

// Any network: set the row's hard evidence, settle Bel(target), copy it. Only the variables whose
// state differs from the previous row (or, for the first row, from the network's own evidence)
// are marked changed, so a row recomputes the paths from them to the root and the downward path
// to the target: the per-query API's cost for the same changes.
void BeliefNetwork::batch_general(const BeliefQuery& query, const std::int64_t* states,
                                  Eigen::Index rows, double* out) {
  const int k = static_cast<int>(query.observed.size());
  const int card = nodes_[query.target].card;
  const int target = pos_[query.target];
  for (Eigen::Index r = 0; r < rows; ++r) {
    const std::int64_t* row = states + r * k;
    for (int j = 0; j < k; ++j) {
      const int v = query.observed[j];
      const std::int64_t s = row[j];
      if (s < -1 || s >= nodes_[v].card) bad_state(r, s, nodes_[v].name, nodes_[v].card);
      set_state(v, s < 0 ? kNone : kHard, static_cast<int>(s));
    }
    const double* bel;
    try {
      bel = settle(target);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("evidence row " + std::to_string(r) + ": " + e.what());
    }
    for (int i = 0; i < card; ++i) out[r * card + i] = bel[i];
  }
}

}  // namespace rapidadapt
