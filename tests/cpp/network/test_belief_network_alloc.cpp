// After compile(), queries allocate nothing: every heap allocation of this executable is counted.
#include <doctest/doctest.h>

#include <cstdlib>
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
