#include "avhmm/inversion/streaming_inverter.h"

#include <algorithm>
#include <string>

#include "avhmm/inversion/visual_smoothing.h"

namespace avhmm {
namespace {

// Moves columns [1, used) of m to [0, used − 1).
void drop_first_column(Eigen::MatrixXd& m, int used) {
  std::copy(m.data() + m.rows(), m.data() + m.rows() * used, m.data());
}

}  // namespace

Result<StreamingInverter> StreamingInverter::Create(ConditionalModel model, const StreamingInversionOptions& options) {
  if (options.lag_frames < 0) return Status::Error("streaming inversion: lag_frames must be >= 0");
  if (options.history_frames < 0) return Status::Error("streaming inversion: history_frames must be >= 0");
  AVHMM_RETURN_IF_ERROR(validate_smoothing_sigma(options.em.smoothing_sigma_frames));
  StreamingInverter inverter(std::move(model), options);
  const Eigen::Index components = inverter.model_.num_components();
  inverter.window_terms_.weighted_audio_log_density.resize(components, 0);
  inverter.window_terms_.conditional_means.resize(components * inverter.model_.visual_dim, 0);
  inverter.window_visual_.resize(inverter.model_.track_dim(), 0);
  inverter.window_audio_.resize(inverter.model_.audio_dim, 0);
  inverter.reset();
  return inverter;
}

void StreamingInverter::reset() {
  window_size_ = 0;
  prior_ = model_.initial;
  window_start_ = frames_accepted_ = frames_emitted_ = 0;
  ready_.clear();
}

void StreamingInverter::reserve_frame() {
  const Eigen::Index capacity = window_visual_.cols();
  if (window_size_ < capacity) return;
  const Eigen::Index grown = std::max<Eigen::Index>(2 * capacity, options_.history_frames + options_.lag_frames + 2);
  window_terms_.weighted_audio_log_density.conservativeResize(Eigen::NoChange, grown);
  window_terms_.conditional_means.conservativeResize(Eigen::NoChange, grown);
  window_visual_.conservativeResize(Eigen::NoChange, grown);
  window_audio_.conservativeResize(Eigen::NoChange, grown);
}

Status StreamingInverter::accept(const Eigen::Ref<const Eigen::VectorXd>& audio_frame) {
  reserve_frame();
  if (audio_frame.size() == window_audio_.rows()) window_audio_.col(window_size_) = audio_frame;
  const Status terms = compute_audio_terms_at(model_, audio_frame.transpose(), window_terms_, window_size_);
  if (!terms.ok()) {
    return Status::Error(terms.message() + " (streaming frame " + std::to_string(frames_accepted_) + ")");
  }
  // Warm start for the new frame: its MMSE estimate under the per-frame mixture posterior.
  const Eigen::MatrixXd no_visual(model_.visual_dim, 0);
  const Status start =
      expectation_step(model_, window_terms_, window_size_, window_size_ + 1, no_visual, model_.initial, frame_expectation_);
  if (!start.ok()) {
    return Status::Error(start.message() + " (streaming frame " + std::to_string(frames_accepted_) + ")");
  }
  // With visual deltas, the static block of the observation's MMSE estimate.
  frame_observation_.resize(model_.visual_dim);
  posterior_mean(model_, window_terms_, window_size_, frame_expectation_, frame_observation_);
  window_visual_.col(window_size_) = frame_observation_.head(model_.track_dim());
  ++window_size_;
  ++frames_accepted_;
  const int decidable = frames_accepted_ - 1 - options_.lag_frames;
  if (decidable >= frames_emitted_) return decide(decidable, /*open_end=*/true);
  return Status::Ok();
}

Status StreamingInverter::finish() {
  if (frames_accepted_ == frames_emitted_) return Status::Ok();
  if (frames_emitted_ == 0 && window_start_ == 0) {
    // Nothing decided yet: the window is the whole utterance, so run exactly batch inversion.
    auto whole = compute_audio_terms(model_, window_audio_.leftCols(window_size_).transpose());
    if (!whole.ok()) return whole.status();
    auto batch = invert_batch(model_, *whole, options_.em);
    if (!batch.ok()) return batch.status();
    for (Eigen::Index t = 0; t < batch->visual.rows(); ++t) ready_.push_back(batch->visual.row(t).transpose());
    window_visual_.leftCols(window_size_) = batch->visual.transpose();
    frames_emitted_ = frames_accepted_;
    return Status::Ok();
  }
  return decide(frames_accepted_ - 1, /*open_end=*/false);
}

Status StreamingInverter::decide(int through_frame, bool open_end) {
  // Keep at most H decided frames before the first undecided one.
  while (window_start_ < frames_emitted_ - options_.history_frames) drop_oldest();
  AVHMM_RETURN_IF_ERROR(run_em(model_, window_terms_, 0, window_size_, prior_, window_visual_.leftCols(window_size_),
                               options_.em, em_scratch_, nullptr, open_end));
  const double sigma = options_.em.smoothing_sigma_frames;
  for (int t = frames_emitted_; t <= through_frame; ++t) {
    if (sigma > 0) {
      // The window's frames after t + L are not known yet when t is due (visual_smoothing.h).
      Eigen::VectorXd smoothed(model_.track_dim());
      smooth_frame(window_visual_.leftCols(window_size_), t - window_start_, sigma, options_.lag_frames, smoothed);
      ready_.push_back(std::move(smoothed));
    } else {
      ready_.push_back(window_visual_.col(t - window_start_));
    }
  }
  frames_emitted_ = through_frame + 1;
  return Status::Ok();
}

void StreamingInverter::drop_oldest() {
  // Forward step on the dropped frame's final estimate: prior' ∝ (prior ∘ b(o_s))ᵀ A. The
  // one-frame E-step's posterior is prior ∘ b(o_s), normalised; a frame impossible under
  // the prior (it cannot be: it was decided) would leave the prior as it is.
  // With visual deltas the frame's observation needs its successor: Δ of the window's first two.
  bool filtered;
  if (model_.visual_deltas == 0) {
    filtered = expectation_step(model_, window_terms_, 0, 1, window_visual_.leftCols(1), prior_, frame_expectation_).ok();
  } else {
    const int frames = std::min(window_size_, 2);
    em_scratch_.observations.resize(model_.visual_dim, frames);
    append_visual_deltas(window_visual_.leftCols(frames), model_.visual_deltas, em_scratch_.observations);
    filtered = expectation_step(model_, window_terms_, 0, 1, em_scratch_.observations.leftCols(1), prior_,
                                frame_expectation_).ok();
  }
  if (filtered) prior_ = model_.transition.transpose() * frame_expectation_.recursions.state_posteriors.col(0);
  else prior_ = model_.transition.transpose() * prior_;
  drop_first_column(window_terms_.weighted_audio_log_density, window_size_);
  drop_first_column(window_terms_.conditional_means, window_size_);
  drop_first_column(window_visual_, window_size_);
  drop_first_column(window_audio_, window_size_);
  --window_size_;
  ++window_start_;
}

Eigen::VectorXd StreamingInverter::take_frame() {
  assert(!ready_.empty());
  Eigen::VectorXd frame = std::move(ready_.front());
  ready_.pop_front();
  return frame;
}

}  // namespace avhmm
