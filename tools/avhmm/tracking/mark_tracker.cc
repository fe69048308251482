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
    const std::vector<int> match = assign_min_cost(cost, std::numeric_limits<double>::max());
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
  Eigen::MatrixXd cost(p, n);
  std::vector<double> gate(p);
  for (int m = 0; m < p; ++m) {
    filters_[m].predict(lost_for_[m] > 0 ? kLostVelocityDamping : 1.0);
    gate[m] = std::min(options_.gate_px + options_.gate_growth_px * lost_for_[m], 4 * options_.gate_px);
    for (int b = 0; b < n; ++b) {
      const double d = (filters_[m].position() - Eigen::Vector2d(blobs[b].x, blobs[b].y)).norm();
      // Normalising by the gate lets one threshold (1) serve marks with different gates.
      cost(m, b) = d / gate[m];
    }
  }
  const std::vector<int> match = assign_min_cost(cost, 1.0);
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
