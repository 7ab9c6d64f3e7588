// BeliefNetwork: Pearl's message passing against brute-force enumeration, a textbook network,
// the naive-Bayes fast path, JSON round trips and every validation error.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "rapidadapt/network/belief_network.hpp"

using rapidadapt::BeliefNetwork;
using rapidadapt::BeliefQuery;
using rapidadapt::CptMatrix;

namespace {

// The message of the std::invalid_argument f throws, or "" when it throws nothing.
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A random polytree (or forest) with its tables and evidence kept alongside for enumeration.
struct Case {
  BeliefNetwork net;
  std::vector<int> card;
  std::vector<std::vector<int>> parents;  // in edge-insertion order
  std::vector<CptMatrix> cpt;
  std::vector<Eigen::VectorXd> evidence;  // lambda_e per variable (ones when none)
};

CptMatrix random_cpt(std::mt19937_64& rng, int rows, int card) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  CptMatrix t(rows, card);
  for (int r = 0; r < rows; ++r) {
    for (int y = 0; y < card; ++y) t(r, y) = u(rng) < 0.1 ? 0.0 : u(rng) * u(rng) + 1e-3;
    if (t.row(r).sum() == 0.0) t(r, 0) = 1.0;
    t.row(r) /= t.row(r).sum();
  }
  return t;
}

Case random_case(std::mt19937_64& rng, int n) {
  Case c;
  std::uniform_int_distribution<int> card_dist(2, 4);
  c.card.resize(n);
  double joint = 1.0;
  for (int v = 0; v < n; ++v) joint *= (c.card[v] = card_dist(rng));
  // Enumeration must stay affordable: shrink cardinalities until the joint has <= 2^20 states.
  while (joint > double(1 << 20)) {
    const int v = std::uniform_int_distribution<int>(0, n - 1)(rng);
    if (c.card[v] > 2) { joint = joint / c.card[v] * (c.card[v] - 1); --c.card[v]; }
  }
  c.parents.resize(n);
  std::vector<std::pair<int, int>> edges;  // parent, child
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 1; i < n; ++i) {
    if (u(rng) < 0.08) continue;  // sometimes a forest
    const int j = std::uniform_int_distribution<int>(0, i - 1)(rng);
    // Lean towards i -> j so that many nodes get several parents (at most 3).
    bool i_parent = u(rng) < 0.65;
    int in_j = 0;
    for (auto& e : edges) in_j += e.second == j;
    if (in_j >= 3) i_parent = false;
    edges.push_back(i_parent ? std::make_pair(i, j) : std::make_pair(j, i));
  }
  std::shuffle(edges.begin(), edges.end(), rng);
  std::vector<int> insertion(n);
  for (int v = 0; v < n; ++v) insertion[v] = v;
  std::shuffle(insertion.begin(), insertion.end(), rng);
  for (int v : insertion) c.net.add_variable("v" + std::to_string(v), c.card[v]);
  for (auto& e : edges) {
    c.net.add_edge("v" + std::to_string(e.first), "v" + std::to_string(e.second));
    c.parents[e.second].push_back(e.first);
  }
  c.cpt.resize(n);
  for (int v = 0; v < n; ++v) {
    int rows = 1;
    for (int p : c.parents[v]) rows *= c.card[p];
    c.cpt[v] = random_cpt(rng, rows, c.card[v]);
    c.net.set_cpt("v" + std::to_string(v), c.cpt[v]);
  }
  c.evidence.resize(n);
  return c;
}

void random_evidence(std::mt19937_64& rng, Case& c) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  c.net.clear_evidence();
  for (size_t v = 0; v < c.card.size(); ++v) {
    const std::string name = "v" + std::to_string(v);
    const double pick = u(rng);
    c.evidence[v] = Eigen::VectorXd::Ones(c.card[v]);
    if (pick < 0.3) {
      const int s = std::uniform_int_distribution<int>(0, c.card[v] - 1)(rng);
      c.evidence[v] = Eigen::VectorXd::Unit(c.card[v], s);
      c.net.set_evidence(name, s);
    } else if (pick < 0.5) {
      for (int i = 0; i < c.card[v]; ++i) c.evidence[v][i] = u(rng) < 0.2 ? 0.0 : 3.0 * u(rng);
      if (c.evidence[v].sum() == 0.0) c.evidence[v][0] = 0.5;
      c.net.set_likelihood(name, c.evidence[v]);
    }
  }
}

// Marginals by summing the full joint; total is P(evidence).
std::vector<Eigen::VectorXd> enumerate(const Case& c, double& total) {
  const int n = static_cast<int>(c.card.size());
  std::vector<Eigen::VectorXd> marg(n);
  for (int v = 0; v < n; ++v) marg[v] = Eigen::VectorXd::Zero(c.card[v]);
  std::vector<int> x(n, 0);
  total = 0.0;
  while (true) {
    double p = 1.0;
    for (int v = 0; v < n && p != 0.0; ++v) {
      int row = 0;
      for (int q : c.parents[v]) row = row * c.card[q] + x[q];
      p *= c.cpt[v](row, x[v]) * c.evidence[v][x[v]];
    }
    if (p != 0.0) {
      total += p;
      for (int v = 0; v < n; ++v) marg[v][x[v]] += p;
    }
    int v = 0;
    while (v < n && ++x[v] == c.card[v]) x[v++] = 0;
    if (v == n) break;
  }
  if (total > 0.0) for (auto& m : marg) m /= total;
  return marg;
}

}  // namespace

TEST_CASE("random polytrees: every marginal equals brute-force enumeration to 1e-10") {
  std::mt19937_64 rng(20261214);
  int checked = 0, impossible = 0, multi_parent = 0;
  for (int trial = 0; trial < 160; ++trial) {
    const int n = 1 + trial % 20;
    Case c = random_case(rng, n);
    for (auto& p : c.parents) multi_parent += p.size() >= 2;
    for (int round = 0; round < 3; ++round) {  // new evidence, same compiled structure
      random_evidence(rng, c);
      double total = 0.0;
      const auto expected = enumerate(c, total);
      if (total == 0.0) {
        ++impossible;
        CHECK(has(error_of([&] { c.net.belief("v0"); }), "probability zero"));
        continue;
      }
      for (int v = 0; v < n; ++v) {
        const Eigen::VectorXd got = c.net.belief("v" + std::to_string(v));
        REQUIRE(got.size() == expected[v].size());
        CHECK((got - expected[v]).cwiseAbs().maxCoeff() <= 1e-10);
        CHECK(std::abs(got.sum() - 1.0) <= 1e-12);
        ++checked;
      }
    }
  }
  CHECK(checked > 3000);
  CHECK(multi_parent > 100);
  MESSAGE("marginals checked: " << checked << ", impossible evidence sets: " << impossible
                                << ", nodes with >= 2 parents: " << multi_parent);
}

TEST_CASE("querying in any order (root first, leaf first) gives the same beliefs") {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 30; ++trial) {
    Case c = random_case(rng, 12);
    random_evidence(rng, c);
    double total = 0.0;
    const auto expected = enumerate(c, total);
    if (total == 0.0) continue;
    for (int v = 11; v >= 0; --v) {
      const Eigen::VectorXd got = c.net.belief("v" + std::to_string(v));
      CHECK((got - expected[v]).cwiseAbs().maxCoeff() <= 1e-10);
    }
  }
}

// Russell & Norvig, "Artificial Intelligence: A Modern Approach", 3rd ed., sec. 14.2 (Fig. 14.2)
// and 14.4.1: the burglary network is a polytree; P(Burglary | JohnCalls, MaryCalls) = <0.284, 0.716>.
TEST_CASE("textbook: the burglary/alarm network reproduces Russell & Norvig's posterior") {
  BeliefNetwork net;
  for (const char* v : {"Burglary", "Earthquake", "Alarm", "JohnCalls", "MaryCalls"}) net.add_variable(v, 2);
  net.add_edge("Burglary", "Alarm");
  net.add_edge("Earthquake", "Alarm");
  net.add_edge("Alarm", "JohnCalls");
  net.add_edge("Alarm", "MaryCalls");
  // State 0 = true, 1 = false.
  net.set_cpt("Burglary", CptMatrix{{0.001, 0.999}});
  net.set_cpt("Earthquake", CptMatrix{{0.002, 0.998}});
  net.set_cpt("Alarm", CptMatrix{{0.95, 0.05}, {0.94, 0.06}, {0.29, 0.71}, {0.001, 0.999}});
  net.set_cpt("JohnCalls", CptMatrix{{0.90, 0.10}, {0.05, 0.95}});
  net.set_cpt("MaryCalls", CptMatrix{{0.70, 0.30}, {0.01, 0.99}});
  net.set_evidence("JohnCalls", 0);
  net.set_evidence("MaryCalls", 0);
  CHECK(net.belief("Burglary")[0] == doctest::Approx(0.284).epsilon(0.002));
  CHECK(net.belief("Burglary")[1] == doctest::Approx(0.716).epsilon(0.002));
  // Prior marginal of the alarm by hand: sum_{b,e} P(b) P(e) P(a | b, e) = 0.002516442.
  net.clear_evidence();
  CHECK(net.belief("Alarm")[0] == doctest::Approx(0.002516442).epsilon(1e-9));
}

TEST_CASE("naive Bayes: factory, fast path and general engine agree to 1e-12, batch = single") {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const int m = 2 + trial % 4, n = 1 + trial % 9;
    Eigen::VectorXd prior = random_cpt(rng, 1, m).row(0).transpose();
    std::vector<CptMatrix> cpts;
    for (int i = 0; i < n; ++i) cpts.push_back(random_cpt(rng, m, 2 + (i % 3)));
    BeliefNetwork net = BeliefNetwork::naive_bayes(prior, cpts);
    REQUIRE(net.is_naive_bayes());
    CHECK(net.name(0) == "B");
    CHECK(net.name(n) == "S" + std::to_string(n));
    std::vector<int> observed;
    for (int i = 1; i <= n; ++i) observed.push_back(i);
    const BeliefQuery query = net.make_query(0, observed);
    std::vector<std::int64_t> states;
    for (int row = 0; row < 20; ++row) {
      for (int i = 0; i < n; ++i) {
        states.push_back(std::uniform_int_distribution<int>(-1, int(cpts[i].cols()) - 1)(rng));
      }
    }
    std::vector<double> batch(20 * m), general_batch(20 * m);
    bool impossible = false;
    try {
      net.belief_batch(query, states.data(), 20, batch.data());
    } catch (const std::invalid_argument&) {
      impossible = true;
    }
    if (impossible) continue;
    net.set_fast_path(false);
    net.belief_batch(query, states.data(), 20, general_batch.data());
    net.set_fast_path(true);
    for (int row = 0; row < 20; ++row) {
      for (int i = 0; i < n; ++i) {
        const auto s = states[row * n + i];
        if (s < 0) net.clear_evidence(i + 1); else net.set_evidence(i + 1, int(s));
      }
      net.set_fast_path(true);
      const Eigen::VectorXd fast = net.belief(0);
      net.set_fast_path(false);
      const Eigen::VectorXd general = net.belief(0);
      // By hand, Eq. 3.2/3.3: Bel(B) = beta prior * prod_i CPT_i lambda(s_i).
      Eigen::VectorXd hand = prior;
      for (int i = 0; i < n; ++i) {
        const auto s = states[row * n + i];
        if (s >= 0) hand = hand.cwiseProduct(cpts[i].col(s));
      }
      hand /= hand.sum();
      CHECK((fast - general).cwiseAbs().maxCoeff() <= 1e-12);
      CHECK((fast - hand).cwiseAbs().maxCoeff() <= 1e-12);
      for (int b = 0; b < m; ++b) {
        CHECK(std::abs(batch[row * m + b] - fast[b]) <= 1e-12);
        CHECK(std::abs(general_batch[row * m + b] - fast[b]) <= 1e-12);
      }
    }
  }
}

TEST_CASE("naive-Bayes batch for any m and up to 3000 sensors = per-query path = log-space reference") {
  // design.md §4.8: the batch is linear in m for every m, not only the unrolled small ones (2..16;
  // above, blocks of 8 behaviors and a narrower last one); its rows must still be the per-query
  // answers (to 1e-12) and sum to one.
  std::mt19937_64 rng(18);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<int> counts;
  for (int m = 2; m <= 20; ++m) counts.push_back(m);
  for (int m : {23, 29, 30, 40, 70}) counts.push_back(m);
  for (int m : counts) {
    for (int n : {1, 7, 300, 3000}) {
      Eigen::VectorXd prior(m);
      for (int b = 0; b < m; ++b) prior[b] = 0.05 + unit(rng);
      prior /= prior.sum();
      std::vector<CptMatrix> cpts;
      for (int i = 0; i < n; ++i) {
        CptMatrix t(m, 2 + i % 3);
        for (int b = 0; b < m; ++b) {
          for (int d = 0; d < t.cols(); ++d) t(b, d) = 0.02 + unit(rng);
          if (n < 300 && unit(rng) < 0.05) t(b, 0) = 0.0;  // some impossible combinations
          t.row(b) /= t.row(b).sum();
        }
        cpts.push_back(t);
      }
      BeliefNetwork net = BeliefNetwork::naive_bayes(prior, cpts);
      std::vector<int> observed;
      for (int i = 1; i <= n; ++i) observed.push_back(i);
      const int rows = 6;
      std::vector<std::int64_t> states;
      for (int r = 0; r < rows; ++r) {
        for (int i = 0; i < n; ++i) {
          const int card = int(cpts[i].cols());
          states.push_back(unit(rng) < 0.1 ? -1 : std::uniform_int_distribution<int>(0, card - 1)(rng));
        }
      }
      const BeliefQuery query = net.make_query(0, observed);
      std::vector<double> batch(rows * m);
      bool any_impossible = false;
      for (int r = 0; r < rows; ++r) {
        CAPTURE(m);
        CAPTURE(n);
        CAPTURE(r);
        bool impossible = false;
        try {
          net.belief_batch(query, states.data() + r * n, 1, batch.data() + r * m);
        } catch (const std::invalid_argument& e) {
          CHECK(has(e.what(), "probability zero"));
          impossible = true;
        }
        // Reference: log P(b) + sum_i log P(s_i | b) in long double, then a stable softmax.
        std::vector<long double> log_p(m);
        for (int b = 0; b < m; ++b) {
          log_p[b] = std::log(static_cast<long double>(prior[b]));
          for (int i = 0; i < n; ++i) {
            const auto s = states[r * n + i];
            if (s >= 0) log_p[b] += std::log(static_cast<long double>(cpts[i](b, s)));
          }
        }
        const long double best = *std::max_element(log_p.begin(), log_p.end());
        CHECK(impossible == std::isinf(best));
        if (impossible) {
          any_impossible = true;
          continue;
        }
        long double total = 0.0L;
        for (int b = 0; b < m; ++b) total += std::exp(log_p[b] - best);
        double sum = 0.0;
        for (int b = 0; b < m; ++b) {
          const double want = static_cast<double>(std::exp(log_p[b] - best) / total);
          const double got = batch[r * m + b];
          sum += got;
          CHECK(std::abs(got - want) <= 1e-12);
          if (want > 1e-200) CHECK(std::abs(got - want) <= 1e-11 * want);
        }
        CHECK(std::abs(sum - 1.0) <= 1e-14);
        if (n <= 300) {  // the per-query path: evidence set one variable at a time
          for (int i = 0; i < n; ++i) {
            const auto s = states[r * n + i];
            if (s < 0) net.clear_evidence(i + 1); else net.set_evidence(i + 1, int(s));
          }
          const Eigen::VectorXd single = net.belief(0);
          for (int b = 0; b < m; ++b) CHECK(std::abs(batch[r * m + b] - single[b]) <= 1e-12);
        }
      }
      net.clear_evidence();
      if (!any_impossible) {  // rows are independent: one call for all of them answers the same
        std::vector<double> all(rows * m);
        net.belief_batch(query, states.data(), rows, all.data());
        CHECK(all == batch);
      }
    }
  }
}

TEST_CASE("batch leaves the network's evidence unchanged and keeps other evidence") {
  BeliefNetwork net = BeliefNetwork::naive_bayes(Eigen::Vector3d(0.5, 0.3, 0.2),
                                                 {CptMatrix{{0.9, 0.1}, {0.5, 0.5}, {0.2, 0.8}},
                                                  CptMatrix{{0.3, 0.7}, {0.6, 0.4}, {0.1, 0.9}}});
  net.set_evidence("S1", 1);
  net.set_likelihood("S2", Eigen::Vector2d(0.2, 0.7));
  const Eigen::VectorXd before = net.belief("B");
  std::vector<std::int64_t> rows = {0, 1, 1};  // S1 only: S2 keeps its likelihood
  std::vector<double> out(6);
  net.belief_batch(net.make_query("B", {"S1"}), rows.data(), 2, out.data());
  CHECK((net.belief("B") - before).cwiseAbs().maxCoeff() == 0.0);
  CHECK(net.evidence_state(1) == 1);
  net.set_evidence("S1", 0);
  for (int b = 0; b < 3; ++b) CHECK(std::abs(out[b] - net.belief("B")[b]) <= 1e-15);
  std::vector<std::int64_t> bad = {0, 2};
  CHECK(has(error_of([&] { net.belief_batch(net.make_query("B", {"S1"}), bad.data(), 2, out.data()); }),
            "evidence row 1: state 2 of 'S1' is out of range"));
  CHECK(net.evidence_state(1) == 0);
}

TEST_CASE("JSON round trip keeps structure and CPTs exactly") {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 10; ++trial) {
    Case c = random_case(rng, 10);
    const BeliefNetwork copy = BeliefNetwork::from_json(c.net.to_json());
    BeliefNetwork again = copy;
    CHECK(again.to_json() == c.net.to_json());
    for (int v = 0; v < c.net.size(); ++v) {
      CHECK(again.name(v) == c.net.name(v));
      CHECK(again.parents(v) == c.net.parents(v));
      CHECK(again.cpt(v) == c.net.cpt(v));
      // Children may be listed in another order, so products may differ in the last bit.
      CHECK((again.belief(v) - c.net.belief(v)).cwiseAbs().maxCoeff() <= 1e-15);
    }
  }
}

TEST_CASE("malformed JSON names the offending field") {
  auto err = [](const std::string& text) { return error_of([&] { BeliefNetwork::from_json(text); }); };
  CHECK(has(err("{"), "not valid JSON"));
  CHECK(has(err("[]"), "(document)"));
  CHECK(has(err("{}"), "(document).variables: missing"));
  CHECK(has(err(R"({"format": "x", "variables": []})"), "format: must be"));
  CHECK(has(err(R"({"variables": [{"card": 2}]})"), "variables[0].name: missing"));
  CHECK(has(err(R"({"variables": [{"name": "A", "card": "2"}]})"), "variables[0].card: must be an integer"));
  CHECK(has(err(R"({"variables": [{"name": "A", "card": 2}]})"), "variables[0].cpt: missing"));
  // Found by fuzz/belief_network.cpp: a card beyond int wrapped (4294967298 was 2), and a number
  // beyond a double escaped as nlohmann's out_of_range.
  CHECK(has(err(R"({"variables": [{"name": "A", "card": 4294967298, "cpt": [[0.5, 0.5]]}]})"),
            "variables[0]: cardinality of 'A' must be between 1 and 65536, got 4294967298"));
  CHECK(has(err(R"({"variables": [{"name": "A", "card": 2, "cpt": [[0.5, 1E400]]}]})"), "not valid JSON"));
  CHECK(has(err(R"({"variables": [{"name": "A", "card": 2, "cpt": [[0.5, "x"]]}]})"), "variables[0].cpt[0][1]: must be a number"));
  CHECK(has(err(R"({"variables": [{"name": "A", "card": 2, "cpt": [[0.5, 0.6]]}]})"), "variables[0].cpt: CPT of 'A' row 0 sums to"));
  CHECK(has(err(R"({"variables": [{"name": "A", "card": 2, "parents": ["Z"], "cpt": [[1, 0]]}]})"),
            "variables[0].parents[0]: unknown variable 'Z'"));
  CHECK(has(err(R"({"variables": [{"name": "A", "card": 2, "cpt": [[1, 0]]}, {"name": "A", "card": 2, "cpt": [[1, 0]]}]})"),
            "variables[1]: duplicate variable name 'A'"));
}

TEST_CASE("validation: every bad input is a clear std::invalid_argument") {
  BeliefNetwork net;
  CHECK(has(error_of([&] { net.add_variable("", 2); }), "non-empty"));
  CHECK(has(error_of([&] { net.add_variable("A", 0); }), "cardinality of 'A' must be between 1"));
  net.add_variable("A", 2);
  net.add_variable("B", 3);
  net.add_variable("C", 2);
  net.add_variable("D", 2);
  CHECK(has(error_of([&] { net.add_variable("A", 2); }), "duplicate variable name 'A'"));
  CHECK(has(error_of([&] { net.add_edge("A", "X"); }), "unknown variable 'X'"));
  CHECK(has(error_of([&] { net.add_edge("A", "A"); }), "self-loop"));
  net.add_edge("A", "B");
  net.add_edge("B", "C");
  CHECK(has(error_of([&] { net.add_edge("A", "B"); }), "duplicate edge"));
  CHECK(has(error_of([&] { net.add_edge("C", "A"); }), "directed cycle"));
  CHECK(has(error_of([&] { net.add_edge("A", "C"); }), "undirected loop"));
  net.add_edge("D", "C");  // C has two parents: B (card 3), D (card 2)

  CHECK(has(error_of([&] { net.set_cpt("C", CptMatrix{{0.5, 0.5}}); }), "expected shape (3, 2, 2)"));
  CHECK(has(error_of([&] { net.set_cpt("C", std::vector<int>{2, 3, 2}, std::vector<double>(12, 0.5).data()); }),
            "has shape (2, 3, 2); expected (3, 2, 2) (parents B, D in edge order"));
  CHECK(has(error_of([&] { net.set_cpt("A", CptMatrix{{1.2, -0.2}}); }), "negative entry"));
  CHECK(has(error_of([&] { net.set_cpt("A", CptMatrix{{0.5, 0.5 + 1e-8}}); }), "within 1e-9"));
  CHECK(error_of([&] { net.set_cpt("A", CptMatrix{{0.5, 0.5 + 1e-10}}); }).empty());
  CHECK(has(error_of([&] { net.set_cpt("A", CptMatrix{{std::nan(""), 0.5}}); }), "non-finite"));
  CHECK(has(error_of([&] { net.compile(); }), "no CPT set for 'B'; expected shape (2, 3)"));
  net.set_cpt("A", CptMatrix{{0.5, 0.5}});
  net.set_cpt("B", CptMatrix{{1.0, 0.0, 0.0}, {0.0, 0.5, 0.5}});
  net.set_cpt("D", CptMatrix{{0.5, 0.5}});
  std::vector<double> c(12, 0.5);
  net.set_cpt("C", {3, 2, 2}, c.data());
  net.compile();

  CHECK(has(error_of([&] { net.set_evidence("A", 2); }), "state 2 of 'A' is out of range; allowed 0..1"));
  CHECK(has(error_of([&] { net.set_evidence("Q", 0); }), "unknown variable 'Q'"));
  CHECK(has(error_of([&] { net.set_likelihood("B", Eigen::Vector2d(1, 1)); }), "expected 3"));
  CHECK(has(error_of([&] { net.set_likelihood("B", Eigen::Vector3d(1, -1, 1)); }), "negative"));
  CHECK(has(error_of([&] { net.set_likelihood("B", Eigen::Vector3d(0, 0, 0)); }), "all zero"));
  CHECK(has(error_of([&] { net.set_likelihood("B", Eigen::Vector3d(1, std::nan(""), 1)); }), "non-finite"));
  CHECK(has(error_of([&] { net.belief(7); }), "out of range"));
  CHECK(has(error_of([&] { net.make_query("B", {"A", "A"}); }), "listed twice"));

  // A = 0 forces B = 0; B = 1 is then impossible.
  net.set_evidence("A", 0);
  net.set_evidence("B", 1);
  CHECK(has(error_of([&] { net.belief("C"); }), "probability zero"));
  CHECK(has(error_of([&] { net.belief("A"); }), "probability zero"));
  net.clear_evidence("B");
  CHECK(net.belief("B")[0] == 1.0);
  net.clear_evidence();
  CHECK(net.belief("B")[0] == doctest::Approx(0.5));

  // Changing edges after set_cpt is caught at compile.
  net.add_variable("E", 2);
  net.add_edge("E", "A");
  CHECK(has(error_of([&] { net.compile(); }), "CPT of 'A' has 1 x 2 entries; expected shape (2, 2)"));
}

TEST_CASE("set_cpt after compile updates values without recompiling") {
  BeliefNetwork net = BeliefNetwork::naive_bayes(Eigen::Vector2d(0.5, 0.5), {CptMatrix{{0.9, 0.1}, {0.2, 0.8}}});
  net.set_evidence("S1", 0);
  CHECK(net.belief("B")[0] == doctest::Approx(0.9 / 1.1));
  net.set_cpt("B", CptMatrix{{0.2, 0.8}});
  CHECK(net.belief("B")[0] == doctest::Approx(0.18 / (0.18 + 0.16)));
  net.set_cpt("S1", CptMatrix{{0.5, 0.5}, {0.5, 0.5}});
  CHECK(net.belief("B")[0] == doctest::Approx(0.2));
}

TEST_CASE("naive Bayes with many sensors and soft evidence everywhere: fast path = general engine") {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int m : {2, 3, 4, 7}) {
    Eigen::VectorXd prior = random_cpt(rng, 1, m).row(0).transpose();
    std::vector<CptMatrix> cpts;
    for (int i = 0; i < 40; ++i) cpts.push_back(random_cpt(rng, m, 2 + i % 3));
    BeliefNetwork net = BeliefNetwork::naive_bayes(prior, cpts);
    for (int round = 0; round < 20; ++round) {
      net.clear_evidence();
      for (int v = 0; v <= 40; ++v) {
        const int card = net.cardinality(v);
        const double pick = u(rng);
        if (pick < 0.5 && v > 0) {
          net.set_evidence(v, std::uniform_int_distribution<int>(0, card - 1)(rng));
        } else if (pick < 0.8) {
          Eigen::VectorXd lik(card);
          for (int d = 0; d < card; ++d) lik[d] = 0.1 + u(rng);
          net.set_likelihood(v, lik);
        }
      }
      Eigen::VectorXd fast, general;
      bool impossible = false;
      net.set_fast_path(true);
      try {
        fast = net.belief(0);
      } catch (const std::invalid_argument&) {
        impossible = true;
      }
      net.set_fast_path(false);
      if (impossible) {
        CHECK(has(error_of([&] { net.belief(0); }), "probability zero"));
        continue;
      }
      general = net.belief(0);
      CHECK((fast - general).cwiseAbs().maxCoeff() <= 1e-12);
      const Eigen::VectorXd leaf = net.belief(40);  // needs the downward pass
      net.set_fast_path(true);
      CHECK((net.belief(40) - leaf).cwiseAbs().maxCoeff() <= 1e-12);
    }
  }
}

TEST_CASE("random polytrees: batch rows (one pass towards the target) equal single queries") {
  std::mt19937_64 rng(123);
  int rows_checked = 0;
  for (int trial = 0; trial < 60; ++trial) {
    Case c = random_case(rng, 2 + trial % 15);
    const int n = static_cast<int>(c.card.size());
    random_evidence(rng, c);
    const int target = std::uniform_int_distribution<int>(0, n - 1)(rng);
    std::vector<int> observed;
    for (int v = 0; v < n; ++v) {
      if (std::uniform_real_distribution<double>(0, 1)(rng) < 0.4) observed.push_back(c.net.index("v" + std::to_string(v)));
    }
    const int t = c.net.index("v" + std::to_string(target));
    const BeliefQuery query = c.net.make_query(t, observed);
    const int k = static_cast<int>(observed.size());
    std::vector<std::int64_t> states;
    for (int r = 0; r < 8; ++r) {
      for (int v : observed) states.push_back(std::uniform_int_distribution<int>(-1, c.net.cardinality(v) - 1)(rng));
    }
    std::vector<double> out(8 * c.net.cardinality(t));
    try {
      c.net.belief_batch(query, states.data(), 8, out.data());
    } catch (const std::invalid_argument& e) {
      CHECK(has(e.what(), "probability zero"));
      continue;
    }
    for (int r = 0; r < 8; ++r) {
      BeliefNetwork single = c.net;  // the batch left c.net's evidence as it was
      for (int j = 0; j < k; ++j) {
        const auto s = states[r * k + j];
        if (s < 0) single.clear_evidence(observed[j]); else single.set_evidence(observed[j], int(s));
      }
      const Eigen::VectorXd expected = single.belief(t);
      for (int i = 0; i < expected.size(); ++i) CHECK(std::abs(out[r * expected.size() + i] - expected[i]) <= 1e-12);
      ++rows_checked;
    }
  }
  CHECK(rows_checked > 150);
}

TEST_CASE("a query made before the structure changed still answers correctly") {
  BeliefNetwork net = BeliefNetwork::naive_bayes(Eigen::Vector2d(0.4, 0.6),
                                                 {CptMatrix{{0.9, 0.1}, {0.3, 0.7}}, CptMatrix{{0.2, 0.8}, {0.6, 0.4}}});
  const BeliefQuery query = net.make_query("S1", {"S2"});
  net.add_variable("Z", 2);
  net.add_edge("S1", "Z");
  net.set_cpt("Z", CptMatrix{{0.5, 0.5}, {0.1, 0.9}});
  net.set_evidence("Z", 1);
  std::vector<std::int64_t> rows = {0, 1};
  std::vector<double> out(4);
  net.belief_batch(query, rows.data(), 2, out.data());
  for (int r = 0; r < 2; ++r) {
    net.set_evidence("S2", int(rows[r]));
    CHECK(std::abs(out[2 * r] - net.belief("S1")[0]) <= 1e-12);
  }
}

TEST_CASE("add_edge (union-find) rejects exactly the edges a breadth-first reference rejects") {
  // The reference: the accepted edges so far, searched breadth first (any direction: a loop;
  // along child links from the child: a directed cycle).
  std::mt19937_64 rng(18);
  int accepted = 0, loops = 0, cycles = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 2 + trial % 24;
    BeliefNetwork net;
    for (int v = 0; v < n; ++v) net.add_variable("v" + std::to_string(v), 2);
    std::vector<std::vector<int>> parents(n), children(n);
    const auto search = [&](int from, int to, bool directed) {
      std::vector<char> seen(n, 0);
      std::vector<int> todo{from};
      seen[from] = 1;
      for (size_t head = 0; head < todo.size(); ++head) {
        const int x = todo[head];
        std::vector<int> next = children[x];
        if (!directed) next.insert(next.end(), parents[x].begin(), parents[x].end());
        for (int y : next) {
          if (y == to) return true;
          if (!seen[y]) { seen[y] = 1; todo.push_back(y); }
        }
      }
      return false;
    };
    std::uniform_int_distribution<int> pick(0, n - 1);
    for (int attempt = 0; attempt < 3 * n; ++attempt) {
      const int p = pick(rng), c = pick(rng);
      std::string expected;
      if (p == c) expected = "self-loop";
      else if (std::count(parents[c].begin(), parents[c].end(), p)) expected = "duplicate edge";
      else if (search(c, p, false)) expected = search(c, p, true) ? "directed cycle" : "undirected loop";
      const std::string got = error_of([&] { net.add_edge("v" + std::to_string(p), "v" + std::to_string(c)); });
      if (expected.empty()) {
        CHECK(got.empty());
        parents[c].push_back(p);
        children[p].push_back(c);
        ++accepted;
      } else {
        CHECK(has(got, expected));
        loops += expected == "undirected loop";
        cycles += expected == "directed cycle";
      }
    }
    for (int v = 0; v < n; ++v) CHECK(net.parents(v) == parents[v]);
  }
  CHECK(accepted > 1000);
  CHECK(loops > 100);
  CHECK(cycles > 100);
}

namespace {

// A forest of `big` nodes in one random polytree (each node attaches to an earlier one, at most
// 3 parents, cards 2-4) and `small` components of 5 nodes, the variables' indices shuffled so that
// components interleave. CPT entries are bounded away from zero, so no evidence is impossible.
// comp[v] is the component (0 the large one).
Case random_forest(std::mt19937_64& rng, int big, int small, std::vector<int>& comp) {
  const int n = big + 5 * small;
  std::vector<int> index(n);
  for (int v = 0; v < n; ++v) index[v] = v;
  std::shuffle(index.begin(), index.end(), rng);
  Case c;
  c.card.resize(n);
  c.parents.resize(n);
  c.cpt.resize(n);
  c.evidence.assign(n, Eigen::VectorXd());
  comp.assign(n, 0);
  std::uniform_int_distribution<int> card_dist(2, 4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int v = 0; v < n; ++v) {
    c.card[v] = card_dist(rng);
    c.evidence[v] = Eigen::VectorXd::Ones(c.card[v]);
    c.net.add_variable("v" + std::to_string(v), c.card[v]);
  }
  int first = 0;
  for (int part = 0; part <= small; ++part) {
    const int size = part == 0 ? big : 5;
    for (int i = 1; i < size; ++i) {
      const int a = index[first + i], b = index[first + int(rng() % i)];
      const bool a_parent = u(rng) < 0.6 && c.parents[b].size() < 3;
      const int p = a_parent ? a : b, ch = a_parent ? b : a;
      c.net.add_edge("v" + std::to_string(p), "v" + std::to_string(ch));
      c.parents[ch].push_back(p);
    }
    for (int i = 0; i < size; ++i) comp[index[first + i]] = part;
    first += size;
  }
  for (int v = 0; v < n; ++v) {
    int rows = 1;
    for (int p : c.parents[v]) rows *= c.card[p];
    c.cpt[v] = CptMatrix(rows, c.card[v]);
    for (int r = 0; r < rows; ++r) {
      for (int y = 0; y < c.card[v]; ++y) c.cpt[v](r, y) = u(rng) + 0.05;
      c.cpt[v].row(r) /= c.cpt[v].row(r).sum();
    }
    c.net.set_cpt("v" + std::to_string(v), c.cpt[v]);
  }
  return c;
}

}  // namespace

TEST_CASE("a 2,000-node random forest: enumeration, per-query path, batch, fresh compile and fast path agree") {
  std::mt19937_64 rng(2000);
  std::vector<int> comp;
  Case c = random_forest(rng, 1900, 20, comp);
  const int n = static_cast<int>(c.card.size());
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int enumerated = 0;
  for (int round = 0; round < 4; ++round) {
    // Change the evidence of about 5% of the variables (hard, soft or cleared): the incremental
    // engine recomputes only what those changes reach.
    for (int v = 0; v < n; ++v) {
      if (u(rng) >= 0.05) continue;
      const double pick = u(rng);
      if (pick < 0.45) {
        const int s = int(rng() % c.card[v]);
        c.evidence[v] = Eigen::VectorXd::Unit(c.card[v], s);
        c.net.set_evidence(v, s);
      } else if (pick < 0.8) {
        for (int i = 0; i < c.card[v]; ++i) c.evidence[v][i] = 0.1 + u(rng);
        c.net.set_likelihood(v, c.evidence[v]);
      } else {
        c.evidence[v] = Eigen::VectorXd::Ones(c.card[v]);
        c.net.clear_evidence(v);
      }
    }
    // Every belief through the per-query path, in a random order.
    std::vector<int> order(n);
    for (int v = 0; v < n; ++v) order[v] = v;
    std::shuffle(order.begin(), order.end(), rng);
    std::vector<Eigen::VectorXd> bel(n);
    for (int v : order) {
      bel[v] = c.net.belief(v);
      CHECK(std::abs(bel[v].sum() - 1.0) <= 1e-12);
    }
    // Small components: brute-force enumeration.
    for (int part = 1; part <= 20; ++part) {
      Case sub;
      std::vector<int> vars, local(n, -1);
      for (int v = 0; v < n; ++v) {
        if (comp[v] == part) { local[v] = static_cast<int>(vars.size()); vars.push_back(v); }
      }
      for (int v : vars) {
        sub.card.push_back(c.card[v]);
        sub.parents.emplace_back();
        for (int p : c.parents[v]) sub.parents.back().push_back(local[p]);
        sub.cpt.push_back(c.cpt[v]);
        sub.evidence.push_back(c.evidence[v]);
      }
      double total = 0.0;
      const auto expected = enumerate(sub, total);
      for (size_t i = 0; i < vars.size(); ++i) {
        CHECK((bel[vars[i]] - expected[i]).cwiseAbs().maxCoeff() <= 1e-10);
        ++enumerated;
      }
    }
    // The same network compiled afresh (every message computed from scratch), queried in reverse.
    BeliefNetwork fresh = BeliefNetwork::from_json(c.net.to_json());
    for (int v = 0; v < n; ++v) fresh.set_likelihood(v, c.evidence[v]);
    double worst = 0.0;
    for (int i = n - 1; i >= 0; --i) worst = std::max(worst, (fresh.belief(order[i]) - bel[order[i]]).cwiseAbs().maxCoeff());
    CHECK(worst <= 1e-12);
    // The fast path does not apply to a forest: off or on, the same beliefs.
    c.net.set_fast_path(round % 2 == 0);
    for (int i = 0; i < n; i += 97) CHECK((c.net.belief(order[i]) - bel[order[i]]).cwiseAbs().maxCoeff() == 0.0);
    c.net.set_fast_path(true);
    // The batch path: rows of evidence on 30 large-component variables; row 0 repeats the
    // network's own evidence, so it must equal the beliefs above.
    std::vector<int> observed;
    for (int v = 0; v < n && observed.size() < 30; ++v) {
      if (comp[v] == 0 && c.net.evidence_state(v) >= 0 && u(rng) < 0.7) observed.push_back(v);
    }
    for (int v = 0; v < n && observed.size() < 30; ++v) {
      if (comp[v] == 0 && !c.net.has_likelihood(v) && c.net.evidence_state(v) < 0 && u(rng) < 0.03) observed.push_back(v);
    }
    const int k = static_cast<int>(observed.size());
    for (int t = 0; t < 5; ++t) {
      int target = int(rng() % n);
      while (std::count(observed.begin(), observed.end(), target)) target = int(rng() % n);
      const BeliefQuery query = c.net.make_query(target, observed);
      const int rows = 6;
      std::vector<std::int64_t> states(rows * k);
      for (int j = 0; j < k; ++j) states[j] = c.net.evidence_state(observed[j]);
      for (int i = k; i < rows * k; ++i) states[i] = int(rng() % (c.card[observed[i % k]] + 1)) - 1;
      const int card = c.card[target];
      std::vector<double> out(rows * card);
      c.net.belief_batch(query, states.data(), rows, out.data());
      for (int i = 0; i < card; ++i) CHECK(std::abs(out[i] - bel[target][i]) <= 1e-12);
      for (int r = 0; r < rows; ++r) {
        BeliefNetwork single = c.net;  // the per-query path on a copy, evidence as in row r
        for (int j = 0; j < k; ++j) {
          const auto s = states[r * k + j];
          if (s < 0) single.clear_evidence(observed[j]); else single.set_evidence(observed[j], int(s));
        }
        const Eigen::VectorXd expected = single.belief(target);
        double sum = 0.0;
        for (int i = 0; i < card; ++i) {
          CHECK(std::abs(out[r * card + i] - expected[i]) <= 1e-12);
          sum += out[r * card + i];
        }
        CHECK(std::abs(sum - 1.0) <= 1e-12);
      }
      // The batch left the network's evidence as it was.
      CHECK((c.net.belief(target) - bel[target]).cwiseAbs().maxCoeff() <= 1e-12);
    }
  }
  CHECK(enumerated == 4 * 100);
}
