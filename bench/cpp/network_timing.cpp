// Timing loop for the benchmark: the C++ cost of one query, without any Python in between.
#include <chrono>
#include <stdexcept>
#include <string>
#include <vector>

#include "network_timing.hpp"

namespace rapidadapt {

double time_single_queries(BeliefNetwork& net, const BeliefQuery& query, const std::int64_t* states,
                           Eigen::Index rows, int repeats) {
  if (rows < 1 || repeats < 1) throw std::invalid_argument("time_single_queries: rows and repeats must be >= 1");
  net.make_query(query.target, query.observed);
  net.compile();
  const int k = static_cast<int>(query.observed.size());
  volatile double sink = 0.0;  // keeps the compiler from dropping the queries
  const auto start = std::chrono::steady_clock::now();
  for (int rep = 0; rep < repeats; ++rep) {
    for (Eigen::Index r = 0; r < rows; ++r) {
      const std::int64_t* row = states + r * k;
      for (int j = 0; j < k; ++j) {
        if (row[j] < 0) net.clear_evidence(query.observed[j]);
        else net.set_evidence(query.observed[j], static_cast<int>(row[j]));
      }
      sink = sink + net.belief(query.target)[0];
    }
  }
  const auto stop = std::chrono::steady_clock::now();
  for (int v : query.observed) net.clear_evidence(v);
  return std::chrono::duration<double, std::nano>(stop - start).count() / (double(rows) * repeats);
}

double time_batch_rows(BeliefNetwork& net, const BeliefQuery& query, const std::int64_t* states,
                       Eigen::Index rows, int repeats) {
  if (rows < 1 || repeats < 1) throw std::invalid_argument("time_batch_rows: rows and repeats must be >= 1");
  net.compile();
  std::vector<double> out(static_cast<std::size_t>(rows) * net.cardinality(query.target));
  volatile double sink = 0.0;
  const auto start = std::chrono::steady_clock::now();
  for (int rep = 0; rep < repeats; ++rep) {
    net.belief_batch(query, states, rows, out.data());
    sink = sink + out[0];
  }
  const auto stop = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::nano>(stop - start).count() / (double(rows) * repeats);
}

std::pair<double, double> time_network_build(const std::vector<int>& cards,
                                             const std::vector<std::vector<int>>& parents,
                                             const std::vector<std::vector<double>>& cpts, int repeats) {
  const size_t n = cards.size();
  if (repeats < 1 || n == 0 || parents.size() != n || cpts.size() != n) {
    throw std::invalid_argument("time_network_build: cards, parents and cpts need one entry per variable, repeats >= 1");
  }
  std::vector<std::string> names(n);
  std::vector<std::vector<int>> shapes(n);
  for (size_t v = 0; v < n; ++v) {
    names[v] = "X" + std::to_string(v);
    for (int p : parents[v]) shapes[v].push_back(cards.at(p));
    shapes[v].push_back(cards[v]);
  }
  double build = 0.0, compile = 0.0;
  volatile int sink = 0;
  for (int rep = 0; rep < repeats; ++rep) {
    const auto start = std::chrono::steady_clock::now();
    BeliefNetwork net;
    for (size_t v = 0; v < n; ++v) net.add_variable(names[v], cards[v]);
    for (size_t v = 0; v < n; ++v) {
      for (int p : parents[v]) net.add_edge(names[p], names[v]);
    }
    for (size_t v = 0; v < n; ++v) net.set_cpt(names[v], shapes[v], cpts[v].data());
    const auto built = std::chrono::steady_clock::now();
    net.compile();
    const auto stop = std::chrono::steady_clock::now();
    sink = sink + net.size();
    build += std::chrono::duration<double, std::nano>(built - start).count();
    compile += std::chrono::duration<double, std::nano>(stop - built).count();
  }
  return {build / (double(n) * repeats), compile / (double(n) * repeats)};
}

double time_full_passes(BeliefNetwork& net, int target, int repeats) {
  if (repeats < 1) throw std::invalid_argument("time_full_passes: repeats must be >= 1");
  net.compile();
  net.clear_evidence();
  // Every variable's ones vector in one buffer: the loop adds no scattered reads of its own.
  std::vector<double> ones;
  std::vector<std::size_t> at;
  for (int v = 0; v < net.size(); ++v) {
    at.push_back(ones.size());
    ones.insert(ones.end(), static_cast<std::size_t>(net.cardinality(v)), 1.0);
  }
  volatile double sink = 0.0;
  const auto start = std::chrono::steady_clock::now();
  for (int rep = 0; rep < repeats; ++rep) {
    for (int v = 0; v < net.size(); ++v) {
      if (rep % 2 == 0) net.set_likelihood(v, Eigen::Map<const Eigen::VectorXd>(ones.data() + at[v], net.cardinality(v)));
      else net.clear_evidence(v);
    }
    sink = sink + net.belief(target)[0];
  }
  const auto stop = std::chrono::steady_clock::now();
  net.clear_evidence();
  return std::chrono::duration<double, std::nano>(stop - start).count() / repeats;
}

}  // namespace rapidadapt
