#pragma once
// Timing of belief-network queries from C++ for bench/bench_network.py: the C++ cost of one query
// through the per-query API, with no Python in between.
#include <cstdint>
#include <utility>
#include <vector>

#include "rapidadapt/network/belief_network.hpp"

namespace rapidadapt {

// Sweeps the rows `repeats` times, each row one query (set_evidence or clear_evidence on every
// observed variable, then belief(target)), and returns the mean nanoseconds per query. The
// network's evidence on the observed variables is cleared afterwards.
double time_single_queries(BeliefNetwork& net, const BeliefQuery& query, const std::int64_t* states,
                           Eigen::Index rows, int repeats);

// Runs belief_batch over all `rows` rows `repeats` times and returns the mean nanoseconds per row:
// the C++ cost of the batch path (for the naive-Bayes network, the per-m table of bench_network).
double time_batch_rows(BeliefNetwork& net, const BeliefQuery& query, const std::int64_t* states,
                       Eigen::Index rows, int repeats);

// Builds the network `repeats` times from plain data (variables "X0".., cards, parents in CPT axis
// order, CPT values in C order) and returns the mean nanoseconds per variable of building
// (add_variable, add_edge, set_cpt) and of compile().
std::pair<double, double> time_network_build(const std::vector<int>& cards,
                                             const std::vector<std::vector<int>>& parents,
                                             const std::vector<std::vector<double>>& cpts, int repeats);

// Mean nanoseconds per query of belief(target) after every variable's evidence changed (soft
// evidence of ones, then cleared, alternately): every message recomputed, a full pass.
double time_full_passes(BeliefNetwork& net, int target, int repeats);

}  // namespace rapidadapt
