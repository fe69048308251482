#include "avhmm/frontend/context.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

namespace avhmm {
namespace {

Status too_short(int64_t frames, const ContextWindow& c) {
  return Status::Error("context: " + context_name(c) + " frames (a window of " + std::to_string(c.width()) +
                       ") is longer than the utterance (" + std::to_string(frames) +
                       " frames); use a smaller context or a longer utterance");
}

}  // namespace

std::string context_name(const ContextWindow& c) {
  if (c.is_symmetric()) return std::to_string(c.past);
  return std::to_string(c.past) + ":" + std::to_string(c.future);
}

Status validate(const ContextWindow& c) {
  if (c.past < 0 || c.past > kMaxContextFrames || c.future < 0 || c.future > kMaxContextFrames)
    return Status::Error("context: " + std::to_string(c.past) + " past and " + std::to_string(c.future) +
                         " future frames is invalid, expected 0.." + std::to_string(kMaxContextFrames) +
                         " frames on each side");
  return Status::Ok();
}

Result<ContextWindow> parse_context(const std::string& text) {
  // Digits only, so "3.5", "-1", "3:" and " 3" are refused rather than read in part.
  const auto number = [](const std::string& s, int& out) {
    if (s.empty() || s.size() > 3 || !std::all_of(s.begin(), s.end(), [](char ch) { return ch >= '0' && ch <= '9'; }))
      return false;
    out = std::stoi(s);
    return true;
  };
  ContextWindow c;
  const size_t colon = text.find(':');
  const bool ok = colon == std::string::npos
                      ? number(text, c.past) && (c.future = c.past, true)
                      : number(text.substr(0, colon), c.past) && number(text.substr(colon + 1), c.future);
  if (!ok)
    return Status::Error("context '" + text + "' is invalid, expected tc (frames on each side) or P:F (past:future frames), e.g. 3 or 5:1");
  AVHMM_RETURN_IF_ERROR(validate(c));
  return c;
}

Result<Eigen::MatrixXd> stack_context(const Eigen::Ref<const Eigen::MatrixXd>& a, ContextWindow context) {
  AVHMM_RETURN_IF_ERROR(validate(context));
  const Eigen::Index T = a.rows(), C = a.cols();
  if (T == 0 || C == 0)
    return Status::Error("context: empty features [" + std::to_string(T) + ", " + std::to_string(C) +
                         "], expected at least one frame of at least one coefficient");
  if (!a.allFinite()) return Status::Error("context: features contain NaN or Inf");
  if (context.width() > T) return too_short(T, context);
  Eigen::MatrixXd out(T, C * context.width());
  for (Eigen::Index t = 0; t < T; ++t) {
    for (int k = 0; k < context.width(); ++k) {
      const Eigen::Index src = std::clamp<Eigen::Index>(t - context.past + k, 0, T - 1);
      out.block(t, k * C, 1, C) = a.row(src);
    }
  }
  return out;
}

Result<ContextStream> ContextStream::Create(int num_coefficients, ContextWindow context) {
  AVHMM_RETURN_IF_ERROR(validate(context));
  if (num_coefficients < 1)
    return Status::Error("context: num_coefficients " + std::to_string(num_coefficients) + " is invalid, expected >= 1");
  return ContextStream(num_coefficients, context);
}

ContextStream::ContextStream(int dim, ContextWindow context) : dim_(dim), context_(context) {
  // Steady state (pop after every push) needs P + F + 1 frames; one spare avoids a memmove per push.
  store_.assign(static_cast<size_t>((context.width() + 1) * dim), 0.0);
}

void ContextStream::reset() {
  store_first_ = 0;
  store_count_ = 0;
  pushed_ = next_out_ = 0;
  finished_ = false;
}

Status ContextStream::push(const Eigen::Ref<const Eigen::VectorXd>& frame) {
  if (finished_) return Status::Error("context stream: push() after finish(); call reset() for a new utterance");
  if (frame.size() != dim_)
    return Status::Error("context stream: frame has " + std::to_string(frame.size()) + " coefficients, expected " +
                         std::to_string(dim_));
  if (!frame.allFinite()) return Status::Error("context stream: frame " + std::to_string(pushed_) + " contains NaN or Inf");
  const size_t D = static_cast<size_t>(dim_);
  if ((store_count_ + 1) * D > store_.size()) {
    // Drop frames no pending output reads (those before next_out_ − P).
    const int64_t keep_from = std::max<int64_t>(store_first_, next_out_ - context_.past);
    const size_t drop = static_cast<size_t>(keep_from - store_first_);
    std::memmove(store_.data(), store_.data() + drop * D, (store_count_ - drop) * D * sizeof(double));
    store_first_ = keep_from;
    store_count_ -= drop;
    if ((store_count_ + 1) * D > store_.size()) store_.resize(2 * store_.size());
  }
  Eigen::Map<Eigen::VectorXd>(store_.data() + store_count_ * D, dim_) = frame;
  ++store_count_;
  ++pushed_;
  return Status::Ok();
}

Status ContextStream::finish() {
  if (finished_) return Status::Error("context stream: finish() called twice");
  if (pushed_ == 0) return Status::Error("context stream: no frames pushed, expected at least one");
  if (context_.width() > pushed_) return too_short(pushed_, context_);
  finished_ = true;
  return Status::Ok();
}

int64_t ContextStream::frames_ready() const {
  const int64_t available = finished_ ? pushed_ : pushed_ - context_.future;
  return std::max<int64_t>(0, available - next_out_);
}

const double* ContextStream::input_frame(int64_t t) const {
  t = std::clamp<int64_t>(t, 0, pushed_ - 1);
  assert(t >= store_first_ && t < store_first_ + static_cast<int64_t>(store_count_));
  return store_.data() + static_cast<size_t>(t - store_first_) * static_cast<size_t>(dim_);
}

bool ContextStream::pop(Eigen::Ref<Eigen::VectorXd> out) {
  if (frames_ready() == 0) return false;
  assert(out.size() == output_dim());
  for (int k = 0; k < context_.width(); ++k)
    out.segment(k * dim_, dim_) = Eigen::Map<const Eigen::VectorXd>(input_frame(next_out_ - context_.past + k), dim_);
  ++next_out_;
  return true;
}

}  // namespace avhmm
