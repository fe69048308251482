// Context stacking for co-articulation (the paper's o_at, ../shared/method.md):
//   o_at = [a_{t−tc}; …; a_t; …; a_{t+tc}],  a_{<0} = a_0,  a_{>T−1} = a_{T−1}
// (edge frames replicated), offline and streaming with a look-ahead of tc frames.
//
// Shapes: a is [T, C]; the stacked result is [T, C·(2tc+1)], row t = the rows t−tc..t+tc
// of a laid end to end, so columns k·C .. k·C + C − 1 hold frame t − tc + k.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"

namespace avhmm {

// Largest context accepted (±tc frames); the paper uses 2..5.
constexpr int kMaxContextFrames = 100;

// Offline stacking. Fails on tc outside [0, kMaxContextFrames], an empty a, non-finite
// entries, and when the context window is longer than the utterance (2tc + 1 > T).
Result<Eigen::MatrixXd> stack_context(const Eigen::Ref<const Eigen::MatrixXd>& a, int tc);

// Streaming stacking: push() frames as they arrive; stacked frame t is ready once frame
// t + tc has been pushed (or at finish()). Gives exactly the rows of stack_context on the
// same frames. Keeps the frames pending outputs read (2tc + 1 when the caller pops after
// every push); no allocation per frame in that steady state.
class ContextStream {
 public:
  static Result<ContextStream> Create(int num_coefficients, int tc);

  int input_dim() const { return dim_; }
  int output_dim() const { return dim_ * (2 * tc_ + 1); }
  int context_frames() const { return tc_; }

  // frame: [C]. Fails on a wrong size, non-finite entries, or after finish().
  Status push(const Eigen::Ref<const Eigen::VectorXd>& frame);
  // End of the utterance: the last tc frames become ready (right edge replicated).
  // Fails, like stack_context, when fewer than 2tc + 1 frames were pushed (the frames
  // already taken are still what stack_context would give for a longer utterance).
  Status finish();
  void reset();

  int64_t frames_pushed() const { return pushed_; }
  // Number of the next stacked frame pop() gives, and how many are ready.
  int64_t next_output_frame() const { return next_out_; }
  int64_t frames_ready() const;
  // Writes stacked frame next_output_frame() into out [C(2tc+1)]; false when none is ready.
  bool pop(Eigen::Ref<Eigen::VectorXd> out);

 private:
  ContextStream(int dim, int tc);
  const double* input_frame(int64_t t) const;  // t clamped to [0, pushed_ − 1]

  int dim_ = 0, tc_ = 0;
  // Input frames [store_first_, store_first_ + store_count_), dim_ values each.
  std::vector<double> store_;
  int64_t store_first_ = 0;
  size_t store_count_ = 0;
  int64_t pushed_ = 0, next_out_ = 0;
  bool finished_ = false;
};

}  // namespace avhmm
