#include "avhmm/inversion/baselines.h"

#include "avhmm/hmm/viterbi.h"

namespace avhmm {

const char* inversion_method_name(InversionMethod method) {
  switch (method) {
    case InversionMethod::kHmmi: return "hmmi";
    case InversionMethod::kViterbi: return "viterbi";
    case InversionMethod::kMmse: return "mmse";
  }
  return "?";
}

Result<InversionMethod> parse_inversion_method(const std::string& name) {
  if (name == "hmmi") return InversionMethod::kHmmi;
  if (name == "viterbi") return InversionMethod::kViterbi;
  if (name == "mmse") return InversionMethod::kMmse;
  return Status::Error("unknown inversion method '" + name + "', expected hmmi, viterbi or mmse");
}

Result<Eigen::MatrixXd> viterbi_state_means(const ConditionalModel& model, const AudioTerms& terms) {
  const Eigen::MatrixXd state_ll = state_log_sum(model, terms.weighted_audio_log_density);
  auto path = viterbi(state_ll, model.initial, model.transition);
  if (!path.ok()) return path.status();
  // With visual deltas the state means' static block is the track.
  Eigen::MatrixXd visual(terms.num_frames(), model.track_dim());
  for (Eigen::Index t = 0; t < visual.rows(); ++t)
    visual.row(t) = model.state_visual_means.row(path->states[t]).head(model.track_dim());
  return visual;
}

Result<Eigen::MatrixXd> estimate_visual(InversionMethod method, const ConditionalModel& model,
                                        const AudioTerms& terms, const InversionOptions& options) {
  switch (method) {
    case InversionMethod::kHmmi: {
      auto result = invert_batch(model, terms, options);
      if (!result.ok()) return result.status();
      return std::move(result->visual);
    }
    case InversionMethod::kViterbi: return viterbi_state_means(model, terms);
    case InversionMethod::kMmse: return mmse_from_audio(model, terms);
  }
  return Status::Error("unknown inversion method");
}

}  // namespace avhmm
