// Minimum-cost assignment of tracks to detections (the Hungarian method), with gating:
// pairs costlier than the gate are never matched, so a lost mark is not pulled onto a
// far-away blob just to make the matching complete.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace avhmm::tracking {

// cost [R, C]. Returns, per row, the matched column or -1. Among the matchings that use
// only pairs with cost <= gate, the one with most pairs and then least total cost.
std::vector<int> assign_min_cost(const Eigen::Ref<const Eigen::MatrixXd>& cost, double gate);

}  // namespace avhmm::tracking
