// Context stacking for co-articulation (the paper's o_at, ../shared/method.md), with P past
// and F future frames (the paper's symmetric ±tc is P = F = tc):
//   o_at = [a_{t−P}; …; a_t; …; a_{t+F}],  a_{<0} = a_0,  a_{>T−1} = a_{T−1}
// (edge frames replicated), offline and streaming with a look-ahead of F frames: F is what
// the context costs a live face in latency, P costs nothing but dimensions.
//
// Shapes: a is [T, C]; the stacked result is [T, C·(P+F+1)], row t = the rows t−P..t+F
// of a laid end to end, so columns k·C .. k·C + C − 1 hold frame t − P + k.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"

namespace avhmm {

// Largest context accepted on either side, in frames; the paper uses tc = 2..5.
constexpr int kMaxContextFrames = 100;

// Which frames around t are stacked: t − past .. t + future.
struct ContextWindow {
  int past = 5;
  int future = 5;

  static ContextWindow symmetric(int tc) { return {tc, tc}; }
  bool is_symmetric() const { return past == future; }
  int width() const { return past + future + 1; }
  bool operator==(const ContextWindow& o) const { return past == o.past && future == o.future; }
  bool operator!=(const ContextWindow& o) const { return !(*this == o); }
};

// "P:F" or a symmetric "tc" (as the CLI and the model spec write it).
std::string context_name(const ContextWindow& context);
// Parses context_name's forms; the error names the text and what was expected.
Result<ContextWindow> parse_context(const std::string& text);
// Fails when either side is outside [0, kMaxContextFrames].
Status validate(const ContextWindow& context);

// Offline stacking. Fails on an invalid window, an empty a, non-finite entries, and when
// the context window is longer than the utterance (P + F + 1 > T).
Result<Eigen::MatrixXd> stack_context(const Eigen::Ref<const Eigen::MatrixXd>& a, ContextWindow context);
inline Result<Eigen::MatrixXd> stack_context(const Eigen::Ref<const Eigen::MatrixXd>& a, int tc) {
  return stack_context(a, ContextWindow::symmetric(tc));
}

// Streaming stacking: push() frames as they arrive; stacked frame t is ready once frame
// t + F has been pushed (or at finish()). Gives exactly the rows of stack_context on the
// same frames. Keeps the frames pending outputs read (P + F + 1 when the caller pops after
// every push); no allocation per frame in that steady state.
class ContextStream {
 public:
  static Result<ContextStream> Create(int num_coefficients, ContextWindow context);

  int input_dim() const { return dim_; }
  int output_dim() const { return dim_ * context_.width(); }
  const ContextWindow& context() const { return context_; }
  // Frames of look-ahead: F.
  int lookahead_frames() const { return context_.future; }

  // frame: [C]. Fails on a wrong size, non-finite entries, or after finish().
  Status push(const Eigen::Ref<const Eigen::VectorXd>& frame);
  // End of the utterance: the last F frames become ready (right edge replicated).
  // Fails, like stack_context, when fewer than P + F + 1 frames were pushed (the frames
  // already taken are still what stack_context would give for a longer utterance).
  Status finish();
  void reset();

  int64_t frames_pushed() const { return pushed_; }
  // Number of the next stacked frame pop() gives, and how many are ready.
  int64_t next_output_frame() const { return next_out_; }
  int64_t frames_ready() const;
  // Writes stacked frame next_output_frame() into out [C(P+F+1)]; false when none is ready.
  bool pop(Eigen::Ref<Eigen::VectorXd> out);

 private:
  ContextStream(int dim, ContextWindow context);
  const double* input_frame(int64_t t) const;  // t clamped to [0, pushed_ − 1]

  int dim_ = 0;
  ContextWindow context_;
  // Input frames [store_first_, store_first_ + store_count_), dim_ values each.
  std::vector<double> store_;
  int64_t store_first_ = 0;
  size_t store_count_ = 0;
  int64_t pushed_ = 0, next_out_ = 0;
  bool finished_ = false;
};

}  // namespace avhmm
