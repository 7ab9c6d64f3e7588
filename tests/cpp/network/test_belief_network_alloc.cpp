// After compile(), queries allocate nothing: every heap allocation of this executable is counted.
#include <doctest/doctest.h>

#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "counting_allocator.hpp"
#include "rapidadapt/network/belief_network.hpp"

using rapidadapt::BeliefNetwork;
using rapidadapt::CptMatrix;

TEST_CASE("queries after compile do not allocate (general engine and fast path)") {
  // A polytree with a three-parent node: A, B, C -> D -> E, D -> F; and a naive-Bayes network.
  BeliefNetwork net;
  for (const char* v : {"A", "B", "C", "D", "E", "F"}) net.add_variable(v, 2);
  for (const char* p : {"A", "B", "C"}) net.add_edge(p, "D");
  net.add_edge("D", "E");
  net.add_edge("D", "F");
  for (const char* v : {"A", "B", "C"}) net.set_cpt(v, CptMatrix{{0.3, 0.7}});
  CptMatrix d(8, 2);
  for (int r = 0; r < 8; ++r) d.row(r) << 0.1 + 0.1 * r, 0.9 - 0.1 * r;
  net.set_cpt("D", d);
  net.set_cpt("E", CptMatrix{{0.8, 0.2}, {0.4, 0.6}});
  net.set_cpt("F", CptMatrix{{0.5, 0.5}, {0.1, 0.9}});
  net.compile();
  BeliefNetwork nb = BeliefNetwork::naive_bayes(Eigen::Vector3d(0.2, 0.3, 0.5),
                                                std::vector<CptMatrix>(8, CptMatrix{{0.9, 0.1}, {0.5, 0.5}, {0.2, 0.7 + 0.1}}));
  const auto query = nb.make_query(0, {1, 2, 3, 4, 5, 6, 7, 8});
  const auto general_query = net.make_query(3, {0, 4});
  const Eigen::Vector2d soft(0.3, 0.9);
  std::vector<std::int64_t> rows = {0, 1, 1, 0, 1, 1, -1, 0, 1, 0, 0, 0, 1, 1, 1, 1};
  std::vector<double> out(6);
  double sink = 0.0;

  const long before = rapidadapt::test::heap_allocations;
  REQUIRE(before > 0);  // the counter does see the allocations of building the networks
  for (int i = 0; i < 100; ++i) {
    net.set_evidence(4, i % 2);
    net.set_likelihood(5, soft);
    sink += net.belief(0)[0] + net.belief(3)[1];
    net.clear_evidence();
    nb.set_evidence(1, i % 2);
    nb.set_likelihood(2, soft);
    sink += nb.belief(0)[0] + nb.belief(3)[0];
    nb.belief_batch(query, rows.data(), 2, out.data());
    net.belief_batch(general_query, rows.data(), 3, out.data());
  }
  CHECK(rapidadapt::test::heap_allocations - before == 0);
  CHECK(sink > 0.0);
}

TEST_CASE("queries on a 4,000-node polytree do not allocate (incremental engine, batch, copies)") {
  // Each node attaches to an earlier one, at most 3 parents, cards 2-4.
  std::mt19937_64 rng(4000);
  const int n = 4000;
  BeliefNetwork net;
  std::vector<std::vector<int>> parents(n);
  for (int v = 0; v < n; ++v) net.add_variable("v" + std::to_string(v), 2 + int(rng() % 3));
  for (int i = 1; i < n; ++i) {
    const int j = int(rng() % i);
    const bool i_parent = rng() % 10 < 6 && parents[j].size() < 3;
    const int p = i_parent ? i : j, c = i_parent ? j : i;
    net.add_edge("v" + std::to_string(p), "v" + std::to_string(c));
    parents[c].push_back(p);
  }
  for (int v = 0; v < n; ++v) {
    int rows = 1;
    for (int p : parents[v]) rows *= net.cardinality(p);
    CptMatrix t = CptMatrix::Constant(rows, net.cardinality(v), 1.0);
    for (int r = 0; r < rows; ++r) t(r, r % t.cols()) += 1.0 + r % 3;
    for (int r = 0; r < rows; ++r) t.row(r) /= t.row(r).sum();
    net.set_cpt("v" + std::to_string(v), t);
  }
  net.compile();
  std::vector<int> observed;
  for (int v = 7; v < n; v += 250) observed.push_back(v);
  const auto query = net.make_query(n - 2, observed);
  std::vector<std::int64_t> rows(4 * observed.size());
  for (size_t i = 0; i < rows.size(); ++i) rows[i] = int(i % 3) - 1;
  std::vector<double> out(4 * net.cardinality(n - 2));
  BeliefNetwork copy = net;
  const Eigen::Vector2d soft(0.3, 0.9);
  const int soft_var = net.cardinality(5) == 2 ? 5 : (net.cardinality(6) == 2 ? 6 : -1);
  double sink = 0.0;

  const long before = rapidadapt::test::heap_allocations;
  for (int i = 0; i < 50; ++i) {
    for (size_t j = 0; j < observed.size(); ++j) net.set_evidence(observed[j], int((i + j) % 2));
    if (soft_var >= 0) net.set_likelihood(soft_var, soft);
    sink += net.belief(n - 1)[0] + net.belief(0)[0] + net.belief(i * 79 % n)[0];
    net.belief_batch(query, rows.data(), 4, out.data());
    for (int v = 0; v < n; v += 3) {  // a third of the network changes: the sweep over all positions
      if (i % 2) net.set_evidence(v, 0); else net.clear_evidence(v);
    }
    sink += net.belief(n / 2)[0];
    copy.set_evidence(observed[0], i % 2);
    sink += copy.belief(n - 1)[0];
  }
  CHECK(rapidadapt::test::heap_allocations - before == 0);
  CHECK(sink > 0.0);
}
