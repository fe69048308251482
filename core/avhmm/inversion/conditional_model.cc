#include "avhmm/inversion/conditional_model.h"

#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Cholesky>

#include "avhmm/inversion/trajectory.h"

namespace avhmm {
namespace {

constexpr double kLog2Pi = 1.8378770664093454836;

std::string component_name(int c, int num_mixtures) {
  return "component (state " + std::to_string(c / num_mixtures) + ", mixture " + std::to_string(c % num_mixtures) + ")";
}

}  // namespace

Result<ConditionalModel> make_conditional_model(const AvHmm& av) {
  const GmmHmm& hmm = av.hmm;
  const int da = av.audio_dim;
  const int k = av.visual_dim();
  if (da <= 0 || k <= 0) {
    return Status::Error("inversion: audio_dim " + std::to_string(da) + " leaves " + std::to_string(k) +
                         " visual dimensions of " + std::to_string(hmm.dim()) + ", expected both > 0");
  }
  if (static_cast<int>(hmm.covariances.size()) != hmm.num_components() ||
      hmm.weights.rows() != hmm.num_states() || hmm.transition.rows() != hmm.num_states() ||
      hmm.num_components() != hmm.num_states() * hmm.num_mixtures()) {
    return Status::Error("inversion: inconsistent HMM shapes (states, mixtures, means, covariances)");
  }
  ConditionalModel out;
  out.covariance_type = hmm.covariance_type;
  out.num_states = hmm.num_states();
  out.num_mixtures = hmm.num_mixtures();
  out.audio_dim = da;
  out.visual_dim = k;
  out.visual_deltas = av.visual_deltas;
  if (av.visual_deltas < 0 || av.visual_deltas > kMaxVisualDeltas || k % (1 + av.visual_deltas) != 0) {
    return Status::Error("inversion: visual_deltas " + std::to_string(av.visual_deltas) + " with " + std::to_string(k) +
                         " visual dimensions, expected 0.." + std::to_string(kMaxVisualDeltas) +
                         " dividing them into (1 + visual_deltas) blocks");
  }
  out.initial = hmm.initial;
  out.transition = hmm.transition;
  out.log_weights = hmm.weights.array().log().matrix();
  out.state_visual_means = Eigen::MatrixXd::Zero(out.num_states, k);
  out.visual_precisions.resize(k, static_cast<Eigen::Index>(hmm.num_components()) * k);
  out.visual_log_normalizers.resize(hmm.num_components());
  const int track = out.track_dim();
  if (out.visual_deltas > 0) {
    out.static_precisions.resize(track, static_cast<Eigen::Index>(hmm.num_components()) * track);
    out.static_log_normalizers.resize(hmm.num_components());
  }
  const bool diagonal = hmm.covariance_type == CovarianceType::kDiagonal;
  if (diagonal) {
    out.audio_inverse_variances.resize(hmm.num_components(), da);
    out.audio_scaled_means.resize(hmm.num_components(), da);
    out.audio_constants.resize(hmm.num_components());
  }

  for (int c = 0; c < hmm.num_components(); ++c) {
    const Eigen::MatrixXd& sigma = hmm.covariances[c];
    ConditionalGaussian g;
    g.audio_mean = hmm.means.row(c).head(da).transpose();
    g.visual_mean = hmm.means.row(c).tail(k).transpose();
    Eigen::MatrixXd residual;
    if (diagonal) {
      const Eigen::VectorXd variance = sigma.diagonal();
      if ((variance.array() <= 0).any() || !variance.allFinite()) {
        return Status::Error("inversion: " + component_name(c, out.num_mixtures) + " has a non-positive variance");
      }
      g.audio_log_normalizer = -0.5 * (da * kLog2Pi + variance.head(da).array().log().sum());
      const Eigen::ArrayXd inverse = variance.head(da).array().inverse();
      out.audio_inverse_variances.row(c) = inverse.matrix().transpose();
      out.audio_scaled_means.row(c) = (g.audio_mean.array() * inverse).matrix().transpose();
      out.audio_constants[c] = out.log_weights(c / out.num_mixtures, c % out.num_mixtures) + g.audio_log_normalizer -
                               0.5 * (g.audio_mean.array().square() * inverse).sum();
      residual = variance.tail(k).asDiagonal();
    } else {
      Eigen::LLT<Eigen::MatrixXd> audio_llt(sigma.topLeftCorner(da, da));
      if (audio_llt.info() != Eigen::Success) {
        return Status::Error("inversion: the audio block of " + component_name(c, out.num_mixtures) +
                             " is not positive definite");
      }
      const Eigen::MatrixXd cholesky = audio_llt.matrixL();
      g.audio_log_normalizer = -0.5 * (da * kLog2Pi + 2.0 * cholesky.diagonal().array().log().sum());
      // B = Σ^va (Σ^a)^-1, via B^T = (Σ^a)^-1 Σ^av.
      const Eigen::MatrixXd regression = audio_llt.solve(sigma.topRightCorner(da, k)).transpose();
      residual = sigma.bottomRightCorner(k, k) - regression * sigma.topRightCorner(da, k);
      residual = 0.5 * (residual + residual.transpose());
      g.audio_projection = make_gaussian_projection(cholesky, g.audio_mean, regression);
    }
    Eigen::LLT<Eigen::MatrixXd> residual_llt(residual);
    if (residual_llt.info() != Eigen::Success) {
      return Status::Error("inversion: " + component_name(c, out.num_mixtures) +
                           " has a joint covariance that is not positive definite (visual residual Σ^v|a)");
    }
    const Eigen::MatrixXd residual_l = residual_llt.matrixL();
    if (out.visual_deltas > 0) {
      // The leading block of a positive definite matrix is positive definite, and its
      // Cholesky factor is the leading block of the whole one's.
      const Eigen::MatrixXd static_l = residual_l.topLeftCorner(track, track);
      out.static_log_normalizers[c] = -0.5 * (track * kLog2Pi + 2.0 * static_l.diagonal().array().log().sum());
      Eigen::LLT<Eigen::MatrixXd> static_llt(residual.topLeftCorner(track, track));
      out.static_precisions.middleCols(static_cast<Eigen::Index>(c) * track, track) =
          static_llt.solve(Eigen::MatrixXd::Identity(track, track));
    }
    out.visual_log_normalizers[c] = -0.5 * (k * kLog2Pi + 2.0 * residual_l.diagonal().array().log().sum());
    out.visual_precisions.middleCols(static_cast<Eigen::Index>(c) * k, k) =
        residual_llt.solve(Eigen::MatrixXd::Identity(k, k));
    const int state = c / out.num_mixtures;
    out.state_visual_means.row(state) += hmm.weights(state, c % out.num_mixtures) * g.visual_mean.transpose();
    out.components.push_back(std::move(g));
  }
  return out;
}

Status compute_audio_terms_at(const ConditionalModel& model, const Eigen::Ref<const Eigen::MatrixXd>& audio,
                              AudioTerms& terms, Eigen::Index first_frame, ProjectionKernel kernel) {
  const int da = model.audio_dim;
  const int k = model.visual_dim;
  const int num_components = model.num_components();
  if (audio.cols() != da) {
    return Status::Error("inversion: audio features have " + std::to_string(audio.cols()) +
                         " dimensions, the model expects " + std::to_string(da));
  }
  if (audio.rows() == 0) return Status::Error("inversion: no audio frames");
  for (Eigen::Index t = 0; t < audio.rows(); ++t) {
    if (!audio.row(t).allFinite()) {
      return Status::Error("inversion: audio frame " + std::to_string(t) + " has a non-finite feature");
    }
  }
  const Eigen::Index num_frames = audio.rows();
  assert(terms.weighted_audio_log_density.rows() == num_components &&
         terms.conditional_means.rows() == static_cast<Eigen::Index>(num_components) * k);
  assert(first_frame >= 0 && first_frame + num_frames <= terms.num_frames() &&
         terms.conditional_means.cols() == terms.weighted_audio_log_density.cols());
  const bool diagonal = model.covariance_type == CovarianceType::kDiagonal;
  if (diagonal) {
    const Eigen::MatrixXd frames = audio.transpose();  // o_at, one frame per column [Da, T]
    // All components at once (B = 0, so the conditional means are the μ^v).
    auto log_density = terms.weighted_audio_log_density.middleCols(first_frame, num_frames);
    log_density.noalias() = model.audio_scaled_means * frames;
    log_density.noalias() -= 0.5 * model.audio_inverse_variances * frames.array().square().matrix();
    log_density.colwise() += model.audio_constants;
    for (int c = 0; c < num_components; ++c) {
      terms.conditional_means.block(static_cast<Eigen::Index>(c) * k, first_frame, k, num_frames).colwise() =
          model.components[c].visual_mean;
    }
    return Status::Ok();
  }
  Eigen::VectorXd distances(num_frames);  // ‖L⁻¹(o_at − μ^a)‖²
  for (int c = 0; c < num_components; ++c) {
    const ConditionalGaussian& g = model.components[c];
    const double log_weight = model.log_weights(c / model.num_mixtures, c % model.num_mixtures);
    auto means = terms.conditional_means.block(static_cast<Eigen::Index>(c) * k, first_frame, k, num_frames);
    project_frames(g.audio_projection, audio, distances, means, kernel);
    means.colwise() += g.visual_mean;
    terms.weighted_audio_log_density.row(c).segment(first_frame, num_frames) =
        (log_weight + g.audio_log_normalizer - 0.5 * distances.array()).matrix().transpose();
  }
  return Status::Ok();
}

Result<AudioTerms> compute_audio_terms(const ConditionalModel& model, const Eigen::Ref<const Eigen::MatrixXd>& audio,
                                       ProjectionKernel kernel) {
  AudioTerms terms;
  terms.weighted_audio_log_density.resize(model.num_components(), audio.rows());
  terms.conditional_means.resize(static_cast<Eigen::Index>(model.num_components()) * model.visual_dim, audio.rows());
  AVHMM_RETURN_IF_ERROR(compute_audio_terms_at(model, audio, terms, 0, kernel));
  return terms;
}

Eigen::MatrixXd state_log_sum(const ConditionalModel& model, const Eigen::Ref<const Eigen::MatrixXd>& component) {
  Eigen::MatrixXd out(component.cols(), model.num_states);
  for (Eigen::Index t = 0; t < component.cols(); ++t) {
    for (int j = 0; j < model.num_states; ++j) {
      const auto block = component.col(t).segment(static_cast<Eigen::Index>(j) * model.num_mixtures, model.num_mixtures);
      const double peak = block.maxCoeff();
      out(t, j) = peak == -std::numeric_limits<double>::infinity() ? peak
                                                                    : peak + std::log((block.array() - peak).exp().sum());
    }
  }
  return out;
}

}  // namespace avhmm
