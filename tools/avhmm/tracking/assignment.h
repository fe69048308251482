// Minimum-cost assignment of tracks to detections (the Hungarian method) where a track may
// also stay unassigned at a price: a lost mark is then left lost rather than pulled onto a
// neighbour's blob, which would push the neighbour off its own.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace avhmm::tracking {

// cost [R, C], +infinity where a pair is not allowed (outside the gate); miss_cost [R].
// Returns, per row, the matched column or -1: the assignment (each column used at most
// once) minimising Σ matched cost + Σ unmatched rows' miss_cost.
std::vector<int> assign_min_cost(const Eigen::Ref<const Eigen::MatrixXd>& cost, const std::vector<double>& miss_cost);

}  // namespace avhmm::tracking
