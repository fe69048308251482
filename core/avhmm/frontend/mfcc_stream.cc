// The streaming wrapper of MfccComputer (declared in mfcc.h): a sample buffer that keeps
// just the samples the next frames need, and a queue of frames not yet taken.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "avhmm/frontend/mfcc.h"

namespace avhmm {

Result<MfccStream> MfccStream::Create(const MfccOptions& options) {
  AVHMM_RETURN_IF_ERROR(validate(options));
  std::optional<RateDoubler> doubler;
  MfccOptions at_rate = options;
  if (reads_doubled_rate(options)) {  // as compute_mfcc does (mfcc.h)
    Result<RateDoubler> created = RateDoubler::Create();
    if (!created.ok()) return created.status();
    doubler = std::move(created).value();
    at_rate.sample_rate_hz *= 2;
  }
  Result<MfccComputer> computer = MfccComputer::Create(at_rate);
  if (!computer.ok()) return computer.status();
  return MfccStream(std::move(computer).value(), std::move(doubler));
}

MfccStream::MfccStream(MfccComputer computer, std::optional<RateDoubler> doubler)
    : computer_(std::move(computer)), conditioner_(computer_.options()), doubler_(std::move(doubler)) {
  const MfccFraming& f = computer_.framing();
  // One window plus a few hops: compaction (a memmove of < W samples) happens every few frames.
  buffer_.assign(static_cast<size_t>(f.window_length + 4 * std::ceil(f.hop_samples) + 64), 0.0);
  frame_scratch_.assign(f.window_length, 0.0);
  ready_.assign(static_cast<size_t>(64 * num_coefficients()), 0.0);
}

void MfccStream::reset() {
  conditioner_.reset();
  buffer_first_ = 0;
  buffer_size_ = 0;
  ready_head_ = ready_count_ = 0;
  next_frame_ = 0;
  samples_accepted_ = 0;
  input_accepted_ = 0;
  if (doubler_) doubler_->reset();
  finished_ = false;
}

Status MfccStream::accept(const float* samples, size_t n) {
  if (finished_) return Status::Error("mfcc stream: accept() after finish(); call reset() to start a new signal");
  if (n > 0 && samples == nullptr) return Status::Error("mfcc stream: null sample pointer");
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(samples[i]))
      return Status::Error("mfcc stream: sample " + std::to_string(input_accepted_ + static_cast<int64_t>(i)) +
                           " is " + (std::isnan(samples[i]) ? "NaN" : "Inf") + ", expected finite samples");
  }
  input_accepted_ += static_cast<int64_t>(n);
  if (doubler_) {
    doubled_.clear();
    doubler_->push(samples, n, doubled_);
    take(doubled_.data(), doubled_.size());
  } else {
    take(samples, n);
  }
  return Status::Ok();
}

void MfccStream::take(const float* samples, size_t n) {
  size_t done = 0;
  while (done < n) {
    if (buffer_size_ == buffer_.size()) {
      // Drop what no later frame reads; the next frame is not ready, so this frees space. With
      // a hop longer than the window the next frame can start past everything buffered: then
      // all of it goes (the samples up to that start arrive later and are dropped in turn).
      const int64_t end = buffer_first_ + static_cast<int64_t>(buffer_size_);
      const int64_t keep_from = std::min(end, std::max(buffer_first_, computer_.framing().first_sample(next_frame_)));
      const size_t drop = static_cast<size_t>(keep_from - buffer_first_);
      assert(drop > 0);
      std::memmove(buffer_.data(), buffer_.data() + drop, (buffer_size_ - drop) * sizeof(double));
      buffer_first_ = keep_from;
      buffer_size_ -= drop;
    }
    const size_t k = std::min(n - done, buffer_.size() - buffer_size_);
    conditioner_.process(samples + done, k, buffer_.data() + buffer_size_);
    buffer_size_ += k;
    done += k;
    samples_accepted_ += static_cast<int64_t>(k);
    emit_ready_frames(false);
  }
}

Status MfccStream::finish() {
  if (finished_) return Status::Error("mfcc stream: finish() called twice; call reset() to start a new signal");
  if (input_accepted_ == 0) return Status::Error("mfcc stream: empty signal (0 samples), expected at least one sample");
  if (doubler_) {  // the doubler's last output, D input samples behind, with silence after the end
    doubled_.clear();
    doubler_->finish(doubled_);
    take(doubled_.data(), doubled_.size());
  }
  finished_ = true;
  emit_ready_frames(true);
  return Status::Ok();
}

int64_t MfccStream::samples_to_next_frame() const {
  if (finished_) return 0;
  const MfccFraming& f = computer_.framing();
  const int64_t needed = f.first_sample(next_frame_) + f.window_length - samples_accepted_;
  // Doubled: each input sample brings two, after the doubler's delay of D input samples.
  if (doubler_) {
    const int64_t delay_left = std::max<int64_t>(0, doubler_->delay_input_samples() - input_accepted_);
    return std::max<int64_t>(1, (needed + 1) / 2 + delay_left);
  }
  return std::max<int64_t>(1, needed);
}

void MfccStream::emit_ready_frames(bool at_end) {
  const MfccFraming& f = computer_.framing();
  const int64_t end = buffer_first_ + static_cast<int64_t>(buffer_size_);
  const int64_t last = at_end ? f.num_frames(samples_accepted_) : INT64_MAX;
  while (next_frame_ < last && (at_end || f.first_sample(next_frame_) + f.window_length <= end)) {
    compute_frame(next_frame_, at_end);
    ++next_frame_;
  }
}

void MfccStream::compute_frame(int64_t t, bool at_end) {
  const MfccFraming& f = computer_.framing();
  const int W = f.window_length;
  const size_t C = static_cast<size_t>(num_coefficients());
  const int64_t s = f.first_sample(t), end = buffer_first_ + static_cast<int64_t>(buffer_size_);
  const double* frame = nullptr;
  if (s >= buffer_first_ && s + W <= end) {
    frame = buffer_.data() + (s - buffer_first_);
  } else {  // zero padding before the signal, or past its end once it is known
    assert(s < 0 || at_end);
    (void)at_end;
    for (int i = 0; i < W; ++i) {
      const int64_t idx = s + i;
      assert(idx < 0 || idx >= buffer_first_);
      frame_scratch_[i] = (idx >= 0 && idx < end) ? buffer_[idx - buffer_first_] : 0.0;
    }
    frame = frame_scratch_.data();
  }
  // Room for one more ready frame: compact the queue first, grow only if still full.
  if ((ready_head_ + ready_count_ + 1) * C > ready_.size()) {
    if (ready_head_ > 0) {
      std::memmove(ready_.data(), ready_.data() + ready_head_ * C, ready_count_ * C * sizeof(double));
      ready_head_ = 0;
    }
    if ((ready_count_ + 1) * C > ready_.size()) ready_.resize(2 * ready_.size());
  }
  computer_.compute(frame, ready_.data() + (ready_head_ + ready_count_) * C);
  ++ready_count_;
}

Eigen::Map<const Eigen::VectorXd> MfccStream::frame(size_t i) const {
  assert(i < ready_count_);
  const size_t C = static_cast<size_t>(num_coefficients());
  return Eigen::Map<const Eigen::VectorXd>(ready_.data() + (ready_head_ + i) * C, static_cast<Eigen::Index>(C));
}

void MfccStream::pop_frames(size_t k) {
  assert(k <= ready_count_);
  ready_head_ += k;
  ready_count_ -= k;
  if (ready_count_ == 0) ready_head_ = 0;
}

bool MfccStream::pop_frame(Eigen::Ref<Eigen::VectorXd> out) {
  if (ready_count_ == 0) return false;
  assert(out.size() == num_coefficients());
  out = frame(0);
  pop_frames(1);
  return true;
}

}  // namespace avhmm
