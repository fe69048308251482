#include "avhmm/inversion/trajectory.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>

namespace avhmm {
namespace {

// Window d (0 static, 1 Δ, 2 ΔΔ) at offsets −1, 0, +1.
constexpr double kWindows[kMaxVisualDeltas + 1][3] = {{0, 1, 0}, {-0.5, 0, 0.5}, {1, -2, 1}};

// A pivot below this share of its row's diagonal means A is numerically singular.
constexpr double kPivotFloor = 1e-12;

Eigen::Index clamp_frame(Eigen::Index t, Eigen::Index width) { return std::min(std::max<Eigen::Index>(t, 0), width - 1); }

}  // namespace

void append_visual_deltas(const Eigen::Ref<const Eigen::MatrixXd>& track, int order,
                          Eigen::Ref<Eigen::MatrixXd> observations) {
  const Eigen::Index k = track.rows(), width = track.cols();
  assert(order >= 0 && order <= kMaxVisualDeltas);
  assert(observations.rows() == (1 + order) * k && observations.cols() == width);
  for (Eigen::Index t = 0; t < width; ++t) {
    const auto before = track.col(clamp_frame(t - 1, width));
    const auto now = track.col(t);
    const auto after = track.col(clamp_frame(t + 1, width));
    for (int d = 0; d <= order; ++d) {
      observations.col(t).segment(d * k, k) = kWindows[d][0] * before + kWindows[d][1] * now + kWindows[d][2] * after;
    }
  }
}

Status banded_cholesky_solve(Eigen::Ref<Eigen::MatrixXd> band, Eigen::Ref<Eigen::VectorXd> rhs, Eigen::Index* failed_row) {
  const Eigen::Index p = band.rows() - 1, n = band.cols();
  assert(rhs.size() == n && p >= 0);
  // L(i, j) = band(i − j, j) for 0 ≤ i − j ≤ p.
  for (Eigen::Index j = 0; j < n; ++j) {
    const Eigen::Index first = std::max<Eigen::Index>(0, j - p);
    double pivot = band(0, j);
    for (Eigen::Index k = first; k < j; ++k) pivot -= band(j - k, k) * band(j - k, k);
    if (!(pivot > kPivotFloor * std::abs(band(0, j))) || !std::isfinite(pivot)) {
      if (failed_row) *failed_row = j;
      return Status::Error("trajectory solve: row " + std::to_string(j) + " has pivot " + std::to_string(pivot) +
                           ", expected a positive definite system");
    }
    const double diagonal = std::sqrt(pivot);
    band(0, j) = diagonal;
    const Eigen::Index last = std::min(n - 1, j + p);
    for (Eigen::Index i = j + 1; i <= last; ++i) {
      double s = band(i - j, j);
      for (Eigen::Index k = std::max<Eigen::Index>(0, i - p); k < j; ++k) s -= band(i - k, k) * band(j - k, k);
      band(i - j, j) = s / diagonal;
    }
  }
  for (Eigen::Index i = 0; i < n; ++i) {  // L y = b
    double s = rhs[i];
    for (Eigen::Index k = std::max<Eigen::Index>(0, i - p); k < i; ++k) s -= band(i - k, k) * rhs[k];
    rhs[i] = s / band(0, i);
  }
  for (Eigen::Index i = n - 1; i >= 0; --i) {  // Lᵀ x = y
    double s = rhs[i];
    for (Eigen::Index k = i + 1; k <= std::min(n - 1, i + p); ++k) s -= band(k - i, i) * rhs[k];
    rhs[i] = s / band(0, i);
  }
  return Status::Ok();
}

Status solve_trajectory(const Eigen::Ref<const Eigen::MatrixXd>& precisions,
                        const Eigen::Ref<const Eigen::MatrixXd>& weighted_means, int order,
                        Eigen::Ref<Eigen::MatrixXd> track, TrajectoryScratch& scratch) {
  const Eigen::Index k = track.rows(), width = track.cols(), d_all = (1 + order) * k;
  assert(order >= 0 && order <= kMaxVisualDeltas);
  assert(precisions.rows() == d_all && precisions.cols() == d_all * width);
  assert(weighted_means.rows() == d_all && weighted_means.cols() == width);
  const Eigen::Index n = width * k;
  // Frames up to 2 apart couple through the delta windows (t−1 and t+1 of one frame t).
  const Eigen::Index p = order == 0 ? k - 1 : 3 * k - 1;
  scratch.band.setZero(p + 1, n);
  scratch.rhs.setZero(n);
  // o_t = Σ_τ A_{t,τ} v_τ over the (clamped) frames τ ∈ {t−1, t, t+1}; window d contributes
  // kWindows[d][τ − t + 1] · I to the rows of block d.
  for (Eigen::Index t = 0; t < width; ++t) {
    const auto p_t = precisions.middleCols(t * d_all, d_all);
    const auto b_t = weighted_means.col(t);
    for (int d1 = 0; d1 <= order; ++d1) {
      for (int o1 = 0; o1 < 3; ++o1) {
        const double w1 = kWindows[d1][o1];
        if (w1 == 0) continue;
        const Eigen::Index a = clamp_frame(t + o1 - 1, width);
        scratch.rhs.segment(a * k, k) += w1 * b_t.segment(d1 * k, k);
        for (int d2 = 0; d2 <= order; ++d2) {
          for (int o2 = 0; o2 < 3; ++o2) {
            const double w2 = kWindows[d2][o2];
            if (w2 == 0) continue;
            const Eigen::Index b = clamp_frame(t + o2 - 1, width);
            if (b > a) continue;  // the lower band only: block (a, b) with a ≥ b
            const double w = w1 * w2;
            for (Eigen::Index i = 0; i < k; ++i) {
              for (Eigen::Index j = 0; j < k; ++j) {
                const Eigen::Index row = a * k + i, col = b * k + j;
                if (row < col) continue;
                scratch.band(row - col, col) += w * p_t(d1 * k + i, d2 * k + j);
              }
            }
          }
        }
      }
    }
  }
  Eigen::Index failed_row = -1;
  const Status solved = banded_cholesky_solve(scratch.band, scratch.rhs, &failed_row);
  if (!solved.ok()) {
    return Status::Error("inversion: frame " + std::to_string(failed_row / k) +
                         " has a singular trajectory system (" + solved.message() + ")");
  }
  for (Eigen::Index t = 0; t < width; ++t) track.col(t) = scratch.rhs.segment(t * k, k);
  return Status::Ok();
}

}  // namespace avhmm
