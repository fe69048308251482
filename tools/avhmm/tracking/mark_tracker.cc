#include "avhmm/tracking/mark_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "avhmm/tracking/assignment.h"

namespace avhmm::tracking {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// How fast a lost mark's predicted velocity dies away, per unseen frame.
constexpr double kLostVelocityDamping = 0.5;

// The translation t maximising the number of predictions within `radius` of a blob after
// adding t (then the smallest summed distance), among the blob-minus-prediction
// differences; zero when fewer than half the marks (at least 2, or the only one) agree.
Eigen::Vector2d common_shift(const std::vector<Eigen::Vector2d>& predicted, const std::vector<Eigen::Vector2d>& seen,
                             double radius) {
  const int p = static_cast<int>(predicted.size()), n = static_cast<int>(seen.size());
  Eigen::Vector2d best = Eigen::Vector2d::Zero();
  int best_inliers = 0;
  double best_residual = std::numeric_limits<double>::infinity();
  for (int m = 0; m < p; ++m)
    for (int b = 0; b < n; ++b) {
      const Eigen::Vector2d t = seen[b] - predicted[m];
      int inliers = 0;
      double residual = 0;
      for (int k = 0; k < p; ++k) {
        double nearest = std::numeric_limits<double>::infinity();
        for (int c = 0; c < n; ++c) nearest = std::min(nearest, (predicted[k] + t - seen[c]).norm());
        if (nearest <= radius) {
          ++inliers;
          residual += nearest;
        }
      }
      if (inliers > best_inliers || (inliers == best_inliers && residual < best_residual)) {
        best_inliers = inliers;
        best_residual = residual;
        best = t;
      }
    }
  const int needed = p == 1 ? 1 : std::max(2, (p + 1) / 2);
  if (best_inliers < needed) return Eigen::Vector2d::Zero();
  // Refine: the mean offset of the inliers' nearest blobs.
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int count = 0;
  for (int k = 0; k < p; ++k) {
    int nearest = -1;
    double d_min = std::numeric_limits<double>::infinity();
    for (int c = 0; c < n; ++c) {
      const double d = (predicted[k] + best - seen[c]).norm();
      if (d < d_min) {
        d_min = d;
        nearest = c;
      }
    }
    if (d_min <= radius) {
      sum += seen[nearest] - predicted[k];
      ++count;
    }
  }
  return sum / count;
}

}  // namespace

Result<MarkTracker> MarkTracker::create(const TrackerOptions& options) {
  if (options.num_marks < 0) return Status::Error("--marks " + std::to_string(options.num_marks) + " is negative");
  if (!(options.gate_px > 0)) return Status::Error("--gate " + std::to_string(options.gate_px) + " px is not positive");
  if (options.gate_growth_px < 0 || options.max_gap_frames < 0)
    return Status::Error("--gate-growth and --max-gap must not be negative");
  if (options.order == InitialOrder::kTemplate) {
    if (options.template_xy.rows() < 1) return Status::Error("the marks template has no marks");
    if (options.num_marks != 0 && options.template_xy.rows() != options.num_marks)
      return Status::Error("the marks template has " + std::to_string(options.template_xy.rows()) +
                           " marks but --marks is " + std::to_string(options.num_marks));
  }
  return MarkTracker(options);
}

Status MarkTracker::initialise(const std::vector<Blob>& blobs) {
  int expected = options_.num_marks;
  if (options_.order == InitialOrder::kTemplate) expected = static_cast<int>(options_.template_xy.rows());
  const int found = static_cast<int>(blobs.size());
  if (found == 0)
    return Status::Error("frame 0: found no marks of the mark colour (check --colour, --min-saturation, --min-area)");
  if (expected != 0 && found != expected)
    return Status::Error("frame 0: found " + std::to_string(found) + " marks, expected " + std::to_string(expected) +
                         " (--marks); the first frame must show every mark once");
  Eigen::MatrixX2d xy(found, 2);
  for (int i = 0; i < found; ++i) xy.row(i) << blobs[i].x, blobs[i].y;
  const Eigen::RowVector2d centre = xy.colwise().mean();
  std::vector<int> order(found);
  std::iota(order.begin(), order.end(), 0);
  if (options_.order == InitialOrder::kAngle) {
    auto angle = [&](int i) {
      const double a = std::atan2(-(xy(i, 1) - centre(1)), xy(i, 0) - centre(0));
      return a < 0 ? a + 2 * M_PI : a;
    };
    std::sort(order.begin(), order.end(), [&](int a, int b) { return angle(a) < angle(b); });
  } else {
    // Centre both point sets and bring the template to the blobs' RMS spread; then the
    // cheapest one-to-one matching numbers the blobs.
    const Eigen::MatrixX2d t = options_.template_xy.rowwise() - options_.template_xy.colwise().mean();
    const Eigen::MatrixX2d d = xy.rowwise() - centre;
    const double ts = std::sqrt(t.squaredNorm() / found), ds = std::sqrt(d.squaredNorm() / found);
    const Eigen::MatrixX2d scaled = ts > 0 ? Eigen::MatrixX2d(t * (ds / ts)) : t;
    Eigen::MatrixXd cost(found, found);
    for (int m = 0; m < found; ++m)
      for (int b = 0; b < found; ++b) cost(m, b) = (scaled.row(m) - d.row(b)).norm();
    // Every template mark must take a blob: leaving one out costs more than any pairing.
    const std::vector<int> match = assign_min_cost(cost, std::vector<double>(found, 1e12));
    for (int m = 0; m < found; ++m) order[m] = match[m];
  }
  rows_.emplace_back(2 * found);
  for (int m = 0; m < found; ++m) {
    filters_.emplace_back(xy.row(order[m]).transpose(), options_.kalman);
    rows_.back()(m) = xy(order[m], 0);
    rows_.back()(found + m) = xy(order[m], 1);
  }
  lost_for_.assign(found, 0);
  return Status::Ok();
}

Status MarkTracker::add_frame(const std::vector<Blob>& blobs) {
  if (frames_ == 0) {
    AVHMM_RETURN_IF_ERROR(initialise(blobs));
    ++frames_;
    return Status::Ok();
  }
  const int p = num_marks(), n = static_cast<int>(blobs.size());
  std::vector<Eigen::Vector2d> predicted(p), seen(n);
  for (int b = 0; b < n; ++b) seen[b] = Eigen::Vector2d(blobs[b].x, blobs[b].y);
  for (int m = 0; m < p; ++m) {
    filters_[m].predict(lost_for_[m] > 0 ? kLostVelocityDamping : 1.0);
    predicted[m] = filters_[m].position();
  }
  // The head moves all marks together, and faster than one mark's filter can follow (a
  // sudden turn, the first frames' unknown velocity): shift every prediction by the common
  // translation that brings most of them near a blob.
  const Eigen::Vector2d shift = common_shift(predicted, seen, 0.5 * options_.gate_px);
  // Pass 1, every mark within the base gate. Leaving a mark unmatched costs the gate, so
  // no pairing pushes a neighbour off its own blob.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd cost(p, n);
  for (int m = 0; m < p; ++m)
    for (int b = 0; b < n; ++b) {
      const double d = (predicted[m] + shift - seen[b]).norm();
      cost(m, b) = d <= options_.gate_px ? d : kInf;
    }
  std::vector<int> match = assign_min_cost(cost, std::vector<double>(p, options_.gate_px));
  // Pass 2, marks already lost against the blobs nobody took, within their grown gates:
  // a mark reappearing after an occlusion may have moved relative to the head.
  std::vector<bool> taken(n, false);
  for (int m = 0; m < p; ++m)
    if (match[m] >= 0) taken[match[m]] = true;
  for (int m = 0; m < p; ++m) {
    const double gate = std::min(options_.gate_px + options_.gate_growth_px * lost_for_[m], 4 * options_.gate_px);
    for (int b = 0; b < n; ++b)
      if (match[m] >= 0 || lost_for_[m] == 0 || taken[b] ||
          (predicted[m] + shift - seen[b]).norm() > gate)
        cost(m, b) = kInf;
      else
        cost(m, b) = (predicted[m] + shift - seen[b]).norm();
  }
  const std::vector<int> second = assign_min_cost(cost, std::vector<double>(p, 4 * options_.gate_px));
  for (int m = 0; m < p; ++m)
    if (match[m] < 0) match[m] = second[m];
  Eigen::VectorXd row = Eigen::VectorXd::Constant(2 * p, kNaN);
  int matched = 0;
  for (int m = 0; m < p; ++m) {
    if (match[m] < 0) {
      ++lost_for_[m];
      continue;
    }
    const Blob& b = blobs[match[m]];
    filters_[m].update(Eigen::Vector2d(b.x, b.y));
    lost_for_[m] = 0;
    row(m) = b.x;  // the measurement itself: unbiased, where the filter would lag
    row(p + m) = b.y;
    ++matched;
  }
  extra_blobs_ += n - matched;
  rows_.push_back(std::move(row));
  ++frames_;
  return Status::Ok();
}

TrackResult MarkTracker::finish() const {
  TrackResult out;
  const int t_count = frames_, p = num_marks();
  out.positions.resize(t_count, 2 * p);
  for (int t = 0; t < t_count; ++t) out.positions.row(t) = rows_[t].transpose();
  out.state.assign(t_count, std::vector<MarkState>(p, MarkState::kMeasured));
  out.extra_blobs = extra_blobs_;
  for (int m = 0; m < p; ++m) {
    int t = 0;
    while (t < t_count) {
      if (!std::isnan(out.positions(t, m))) {
        ++t;
        continue;
      }
      const int first = t;
      while (t < t_count && std::isnan(out.positions(t, m))) ++t;
      const int last = t - 1;
      TrackLoss loss{m, first, last, false};
      // Interpolate only between two seen frames: a loss at the end has no far side.
      if (first > 0 && t < t_count && last - first + 1 <= options_.max_gap_frames) {
        loss.interpolated = true;
        for (int f = first; f <= last; ++f) {
          const double w = static_cast<double>(f - first + 1) / (t - first + 1);
          for (int axis = 0; axis < 2; ++axis) {
            const int c = axis * p + m;
            out.positions(f, c) = (1 - w) * out.positions(first - 1, c) + w * out.positions(t, c);
          }
        }
      }
      for (int f = first; f <= last; ++f) out.state[f][m] = loss.interpolated ? MarkState::kInterpolated : MarkState::kMissing;
      out.losses.push_back(loss);
    }
  }
  return out;
}

}  // namespace avhmm::tracking
