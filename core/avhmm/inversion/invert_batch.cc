#include "avhmm/inversion/invert_batch.h"

#include <cmath>
#include <string>

#include "avhmm/common/random.h"
#include "avhmm/inversion/visual_smoothing.h"

namespace avhmm {

Result<Eigen::MatrixXd> mmse_from_audio(const ConditionalModel& model, const AudioTerms& terms, double* log_likelihood) {
  EmScratch scratch;
  const Eigen::MatrixXd no_visual(model.visual_dim, 0);
  AVHMM_RETURN_IF_ERROR(
      expectation_step(model, terms, 0, terms.num_frames(), no_visual, model.initial, scratch.expectation));
  if (log_likelihood) *log_likelihood = scratch.expectation.log_likelihood;
  if (model.visual_deltas > 0) {
    Eigen::MatrixXd track(model.track_dim(), terms.num_frames());
    AVHMM_RETURN_IF_ERROR(track_maximization_step(model, terms, 0, scratch, track));
    return Eigen::MatrixXd(track.transpose());
  }
  Eigen::MatrixXd visual(model.visual_dim, terms.num_frames());
  posterior_mean(model, terms, 0, scratch.expectation, visual);
  return Eigen::MatrixXd(visual.transpose());
}

Status track_expectation_step(const ConditionalModel& model, const AudioTerms& terms, int begin, int end,
                              const Eigen::Ref<const Eigen::MatrixXd>& track, const Eigen::VectorXd& prior,
                              EmScratch& scratch, bool open_end) {
  if (model.visual_deltas == 0) return expectation_step(model, terms, begin, end, track, prior, scratch.expectation);
  scratch.observations.resize(model.visual_dim, track.cols());
  append_visual_deltas(track, model.visual_deltas, scratch.observations);
  return expectation_step(model, terms, begin, end, scratch.observations, prior, scratch.expectation, open_end);
}

Status track_maximization_step(const ConditionalModel& model, const AudioTerms& terms, int begin, EmScratch& scratch,
                               Eigen::Ref<Eigen::MatrixXd> track, bool open_end) {
  if (model.visual_deltas == 0) return maximization_step(model, terms, begin, scratch.expectation, track);
  return trajectory_maximization_step(model, terms, begin, scratch.expectation, track, scratch.trajectory, open_end);
}

Result<Eigen::MatrixXd> initial_visual_estimate(const ConditionalModel& model, const AudioTerms& terms,
                                                const InversionOptions& options) {
  if (options.init == InversionInit::kAudio) return mmse_from_audio(model, terms);
  // Around the model's visual means: mean and spread of μ^v over states (weighted by π is
  // not meaningful for an ergodic model, so states count equally), plus unit floor.
  const int k = model.track_dim();
  const Eigen::VectorXd mean = model.state_visual_means.leftCols(k).colwise().mean().transpose();
  Eigen::VectorXd spread =
      ((model.state_visual_means.leftCols(k).rowwise() - mean.transpose()).array().square().colwise().mean())
          .sqrt()
          .transpose();
  for (Eigen::Index i = 0; i < spread.size(); ++i) {
    if (!(spread[i] > 0)) spread[i] = 1.0;
  }
  Random random(options.seed);  // portable: native and wasm draw the same numbers
  Eigen::MatrixXd visual(terms.num_frames(), k);
  for (Eigen::Index t = 0; t < visual.rows(); ++t) {
    for (Eigen::Index i = 0; i < visual.cols(); ++i) visual(t, i) = mean[i] + spread[i] * random.normal();
  }
  return visual;
}

Status run_em(const ConditionalModel& model, const AudioTerms& terms, int begin, int end, const Eigen::VectorXd& prior,
              Eigen::Ref<Eigen::MatrixXd> visual, const InversionOptions& options, EmScratch& scratch,
              InversionResult* trace, bool open_end) {
  assert(begin >= 0 && begin < end && end <= terms.num_frames());
  assert(visual.rows() == model.track_dim() && visual.cols() == end - begin);
  if (options.max_iterations < 0) return Status::Error("inversion: max_iterations must be >= 0");
  bool converged = false;
  for (int iteration = 0;; ++iteration) {
    AVHMM_RETURN_IF_ERROR(track_expectation_step(model, terms, begin, end, visual, prior, scratch, open_end));
    if (trace) trace->log_likelihoods.push_back(scratch.expectation.log_likelihood);
    if (iteration == options.max_iterations || converged) break;
    scratch.updated.resize(visual.rows(), visual.cols());
    AVHMM_RETURN_IF_ERROR(track_maximization_step(model, terms, begin, scratch, scratch.updated, open_end));
    const double moved = (scratch.updated - visual).cwiseAbs().maxCoeff();
    visual = scratch.updated;
    converged = moved <= options.tolerance;
    if (trace) {
      trace->iterations = iteration + 1;
      trace->converged = converged;
    }
  }
  return Status::Ok();
}

Result<InversionResult> invert_window(const ConditionalModel& model, const AudioTerms& terms, int begin, int end,
                                      const Eigen::VectorXd& prior, Eigen::MatrixXd visual,
                                      const InversionOptions& options) {
  assert(visual.rows() == end - begin && visual.cols() == model.track_dim());
  InversionResult result;
  Eigen::MatrixXd estimate = visual.transpose();
  EmScratch scratch;
  AVHMM_RETURN_IF_ERROR(run_em(model, terms, begin, end, prior, estimate, options, scratch, &result));
  result.visual = estimate.transpose();
  return result;
}

Result<InversionResult> invert_batch(const ConditionalModel& model, const AudioTerms& terms,
                                     const InversionOptions& options) {
  AVHMM_RETURN_IF_ERROR(validate_smoothing_sigma(options.smoothing_sigma_frames));
  auto initial = initial_visual_estimate(model, terms, options);
  if (!initial.ok()) return initial.status();
  auto result = invert_window(model, terms, 0, terms.num_frames(), model.initial, std::move(initial).value(), options);
  if (result.ok() && options.smoothing_sigma_frames > 0)
    result->visual = smooth_track(result->visual.transpose(), options.smoothing_sigma_frames).transpose();
  return result;
}

}  // namespace avhmm
