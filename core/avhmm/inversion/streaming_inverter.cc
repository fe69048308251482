#include "avhmm/inversion/streaming_inverter.h"

#include <string>

namespace avhmm {
namespace {

// Appends one frame's audio terms below the window's.
void append_rows(AudioTerms& window, const AudioTerms& frame) {
  const Eigen::Index rows = window.weighted_audio_log_density.rows();
  window.weighted_audio_log_density.conservativeResize(rows + 1, frame.weighted_audio_log_density.cols());
  window.weighted_audio_log_density.row(rows) = frame.weighted_audio_log_density.row(0);
  window.conditional_means.conservativeResize(rows + 1, frame.conditional_means.cols());
  window.conditional_means.row(rows) = frame.conditional_means.row(0);
}

void remove_first_row(Eigen::MatrixXd& m) {
  const Eigen::Index rows = m.rows() - 1;
  m.topRows(rows) = m.bottomRows(rows).eval();
  m.conservativeResize(rows, Eigen::NoChange);
}

}  // namespace

Result<StreamingInverter> StreamingInverter::Create(ConditionalModel model, const StreamingInversionOptions& options) {
  if (options.lag_frames < 0) return Status::Error("streaming inversion: lag_frames must be >= 0");
  if (options.history_frames < 0) return Status::Error("streaming inversion: history_frames must be >= 0");
  StreamingInverter inverter(std::move(model), options);
  inverter.reset();
  return inverter;
}

void StreamingInverter::reset() {
  const Eigen::Index components = static_cast<Eigen::Index>(model_.components.size());
  window_terms_.weighted_audio_log_density.resize(0, components);
  window_terms_.conditional_means.resize(0, components * model_.visual_dim);
  window_visual_.resize(0, model_.visual_dim);
  prior_ = model_.initial;
  window_start_ = frames_accepted_ = frames_emitted_ = 0;
  ready_.clear();
}

Status StreamingInverter::accept(const Eigen::Ref<const Eigen::VectorXd>& audio_frame) {
  auto frame_terms = compute_audio_terms(model_, audio_frame.transpose());
  if (!frame_terms.ok()) {
    return Status::Error(frame_terms.message() + " (streaming frame " + std::to_string(frames_accepted_) + ")");
  }
  append_rows(window_terms_, *frame_terms);
  // Warm start for the new frame: its MMSE estimate under the per-frame mixture posterior.
  auto start = mmse_from_audio(model_, *frame_terms);
  if (!start.ok()) return start.status();
  window_visual_.conservativeResize(window_visual_.rows() + 1, Eigen::NoChange);
  window_visual_.row(window_visual_.rows() - 1) = start->row(0);
  ++frames_accepted_;
  const int decidable = frames_accepted_ - 1 - options_.lag_frames;
  if (decidable >= frames_emitted_) return decide(decidable);
  return Status::Ok();
}

Status StreamingInverter::finish() {
  if (frames_accepted_ == frames_emitted_) return Status::Ok();
  if (frames_emitted_ == 0 && window_start_ == 0) {
    // Nothing decided yet: the window is the whole utterance, so run exactly batch inversion.
    auto batch = invert_batch(model_, window_terms_, options_.em);
    if (!batch.ok()) return batch.status();
    window_visual_ = batch->visual;
    for (Eigen::Index t = 0; t < window_visual_.rows(); ++t) ready_.push_back(window_visual_.row(t).transpose());
    frames_emitted_ = frames_accepted_;
    return Status::Ok();
  }
  return decide(frames_accepted_ - 1);
}

Status StreamingInverter::decide(int through_frame) {
  // Keep at most H decided frames before the first undecided one.
  while (window_start_ < frames_emitted_ - options_.history_frames) drop_oldest();
  const int length = frames_accepted_ - window_start_;
  auto result = invert_window(model_, window_terms_, 0, length, prior_, window_visual_, options_.em);
  if (!result.ok()) return result.status();
  window_visual_ = std::move(result->visual);
  for (int t = frames_emitted_; t <= through_frame; ++t) {
    ready_.push_back(window_visual_.row(t - window_start_).transpose());
  }
  frames_emitted_ = through_frame + 1;
  return Status::Ok();
}

void StreamingInverter::drop_oldest() {
  // Forward step on the dropped frame's final estimate: prior' ∝ (prior ∘ b(o_s))ᵀ A.
  Eigen::MatrixXd component, state_ll;
  joint_log_densities(model_, window_terms_, 0, 1, window_visual_.topRows(1), component, state_ll);
  Eigen::VectorXd filtered = prior_.array() * (state_ll.row(0).array() - state_ll.row(0).maxCoeff()).exp().transpose();
  const double total = filtered.sum();
  filtered = total > 0 ? Eigen::VectorXd(filtered / total) : prior_;
  prior_ = model_.transition.transpose() * filtered;
  remove_first_row(window_terms_.weighted_audio_log_density);
  remove_first_row(window_terms_.conditional_means);
  remove_first_row(window_visual_);
  ++window_start_;
}

Eigen::VectorXd StreamingInverter::take_frame() {
  assert(!ready_.empty());
  Eigen::VectorXd frame = std::move(ready_.front());
  ready_.pop_front();
  return frame;
}

}  // namespace avhmm
