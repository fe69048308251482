#include "avhmm/tracking/assignment.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace avhmm::tracking {

std::vector<int> assign_min_cost(const Eigen::Ref<const Eigen::MatrixXd>& cost, const std::vector<double>& miss_cost) {
  const int rows = static_cast<int>(cost.rows()), cols = static_cast<int>(cost.cols());
  assert(static_cast<int>(miss_cost.size()) == rows);
  std::vector<int> match(rows, -1);
  if (rows == 0) return match;
  // Columns cols..cols+rows-1 are "row r unassigned" (miss_cost[r] for row r only); the
  // problem is padded to a square n×n with zero-cost rows. Forbidden pairs cost `big`,
  // more than any feasible total, so they are never chosen.
  const int n = cols + rows;
  double feasible_sum = 0;
  for (int r = 0; r < rows; ++r) {
    feasible_sum += std::abs(miss_cost[r]);
    for (int c = 0; c < cols; ++c)
      if (std::isfinite(cost(r, c))) feasible_sum += std::abs(cost(r, c));
  }
  const double big = 2 * feasible_sum + 1;
  auto a = [&](int r, int c) {
    if (r >= rows) return 0.0;
    if (c < cols) return std::isfinite(cost(r, c)) ? cost(r, c) : big;
    return c - cols == r ? miss_cost[r] : big;
  };
  // Shortest augmenting paths with potentials u, v (1-based, column 0 is the sentinel).
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0), v(n + 1, 0);
  std::vector<int> p(n + 1, 0), way(n + 1, 0);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(n + 1, inf);
    std::vector<bool> used(n + 1, false);
    do {
      used[j0] = true;
      const int i0 = p[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double cur = a(i0 - 1, j - 1) - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= n; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0);
  }
  for (int j = 1; j <= n; ++j) {
    const int r = p[j] - 1, c = j - 1;
    if (r < rows && c < cols && std::isfinite(cost(r, c))) match[r] = c;
  }
  return match;
}

}  // namespace avhmm::tracking
