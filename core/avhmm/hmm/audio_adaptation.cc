#include "avhmm/hmm/audio_adaptation.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "avhmm/hmm/gaussian.h"

namespace avhmm {
namespace {

constexpr double kSchurMargin = 1e-3;  // kPaper repair: Schur complement ≥ this × Σ^v (whitened)

// kPaper: the largest s ≤ 1 with Σ^v - s² Σ^va (Σ^a)⁻¹ Σ^av ⪰ kSchurMargin Σ^v.
double cross_shrink(const Eigen::MatrixXd& sigma_a, const Eigen::MatrixXd& sigma_av,
                    const Eigen::MatrixXd& sigma_v) {
  const Eigen::LLT<Eigen::MatrixXd> la(sigma_a), lv(sigma_v);
  // C = Σ^va (Σ^a)⁻¹ Σ^av, whitened by Σ^v = L Lᵀ: L⁻¹ C L⁻ᵀ = Wᵀ W, W = La⁻¹ Σ^av L⁻ᵀ.
  const Eigen::MatrixXd w = la.matrixL().solve(sigma_av);
  const Eigen::MatrixXd wt = lv.matrixL().solve(w.transpose());  // L⁻¹ Σ^va La⁻ᵀ
  const Eigen::MatrixXd whitened = wt * wt.transpose();
  const double lambda = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(whitened, Eigen::EigenvaluesOnly)
                            .eigenvalues()
                            .maxCoeff();
  if (lambda <= 1.0 - kSchurMargin) return 1.0;
  return std::sqrt((1.0 - kSchurMargin) / lambda);
}

}  // namespace

Result<GmmHmm> audio_marginal_hmm(const AvHmm& model) {
  AVHMM_RETURN_IF_ERROR(validate(model.hmm));
  const int D = model.hmm.dim(), Da = model.audio_dim;
  if (Da < 1 || Da >= D)
    return Status::Error("audio_marginal_hmm: audio_dim " + std::to_string(Da) + ", expected 1.." +
                         std::to_string(D - 1) + " (D = " + std::to_string(D) + ")");
  GmmHmm audio;
  audio.covariance_type = model.hmm.covariance_type;
  audio.initial = model.hmm.initial;
  audio.transition = model.hmm.transition;
  audio.weights = model.hmm.weights;
  audio.means = model.hmm.means.leftCols(Da);
  for (const auto& s : model.hmm.covariances) audio.covariances.push_back(s.topLeftCorner(Da, Da));
  return audio;
}

Result<AvHmm> feed_back_audio(const AvHmm& model, const GmmHmm& audio, FeedbackRule rule,
                              FeedbackReport* report) {
  assert(report != nullptr);
  *report = FeedbackReport{};
  AVHMM_RETURN_IF_ERROR(validate(model.hmm));
  AVHMM_RETURN_IF_ERROR(validate(audio));
  const int D = model.hmm.dim(), Da = model.audio_dim, Dv = D - Da, K = model.hmm.num_components();
  if (audio.dim() != Da || audio.num_components() != K || audio.covariance_type != model.hmm.covariance_type)
    return Status::Error("feed_back_audio: the audio HMM has " + std::to_string(audio.num_components()) +
                         " Gaussians of dimension " + std::to_string(audio.dim()) + ", expected " +
                         std::to_string(K) + " of dimension audio_dim = " + std::to_string(Da) +
                         " and the same covariance type");
  AvHmm out = model;
  for (int k = 0; k < K; ++k) {
    const Eigen::MatrixXd& joint = model.hmm.covariances[k];
    const Eigen::MatrixXd& new_a = audio.covariances[k];
    Eigen::MatrixXd& s = out.hmm.covariances[k];
    if (rule == FeedbackRule::kConditional) {
      const Eigen::MatrixXd old_a = joint.topLeftCorner(Da, Da);
      const Eigen::MatrixXd old_av = joint.topRightCorner(Da, Dv);
      // B = Σ^va (Σ^a)⁻¹, by a Cholesky solve: Bᵀ = (Σ^a)⁻¹ Σ^av.
      const Eigen::MatrixXd bt = old_a.llt().solve(old_av);  // [Da, Dv]
      const Eigen::MatrixXd residual = joint.bottomRightCorner(Dv, Dv) - bt.transpose() * old_av;
      const Eigen::MatrixXd new_av = new_a * bt;  // Σ^av' = Σ^a' Bᵀ
      s.topLeftCorner(Da, Da) = new_a;
      s.topRightCorner(Da, Dv) = new_av;
      s.bottomLeftCorner(Dv, Da) = new_av.transpose();
      Eigen::MatrixXd new_v = residual + bt.transpose() * new_av;
      s.bottomRightCorner(Dv, Dv) = 0.5 * (new_v + new_v.transpose());
      out.hmm.means.row(k).tail(Dv) +=
          ((audio.means.row(k) - model.hmm.means.row(k).head(Da)) * bt);  // μ^v += B (μ^a' - μ^a)
      out.hmm.means.row(k).head(Da) = audio.means.row(k);
      continue;
    }
    s.topLeftCorner(Da, Da) = new_a;
    out.hmm.means.row(k).head(Da) = audio.means.row(k);
    if (Eigen::LLT<Eigen::MatrixXd>(s).info() == Eigen::Success) continue;
    const double shrink = cross_shrink(new_a, joint.topRightCorner(Da, Dv), joint.bottomRightCorner(Dv, Dv));
    s.topRightCorner(Da, Dv) *= shrink;
    s.bottomLeftCorner(Dv, Da) *= shrink;
    ++report->repaired_covariances;
    report->smallest_shrink = std::min(report->smallest_shrink, shrink);
  }
  if (Status st = validate(out.hmm); !st.ok())
    return Status::Error("feed_back_audio: the rebuilt model is invalid (" + st.message() + ")");
  return out;
}

Result<AdaptationResult> adapt_audio(const AvHmm& model, const std::vector<Eigen::MatrixXd>& audio_sequences,
                                     const AdaptationOptions& options) {
  auto audio = audio_marginal_hmm(model);
  if (!audio.ok()) return audio.status();
  BaumWelchOptions training = options.training;
  training.update = UpdateFlags{};
  training.update.initial = training.update.transition = training.update.weights = false;
  AdaptationResult result;
  result.audio = std::move(*audio);
  auto report = baum_welch(audio_sequences, training, &result.audio);
  if (!report.ok()) return Status::Error("adapt_audio: " + report.message());
  result.training = std::move(*report);
  auto fed = feed_back_audio(model, result.audio, options.feedback, &result.feedback);
  if (!fed.ok()) return fed.status();
  result.model = std::move(*fed);
  return result;
}

}  // namespace avhmm
