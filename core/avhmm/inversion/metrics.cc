#include "avhmm/inversion/metrics.h"

#include <cmath>
#include <string>

namespace avhmm {

Result<InversionScores> score_inversion(const Eigen::Ref<const Eigen::MatrixXd>& truth,
                                        const Eigen::Ref<const Eigen::MatrixXd>& estimate) {
  if (truth.rows() != estimate.rows() || truth.cols() != estimate.cols()) {
    return Status::Error("scores: estimate is " + std::to_string(estimate.rows()) + "x" +
                         std::to_string(estimate.cols()) + ", truth is " + std::to_string(truth.rows()) + "x" +
                         std::to_string(truth.cols()));
  }
  if (truth.rows() < 2 || truth.cols() < 1) return Status::Error("scores: need at least 2 frames and 1 dimension");
  if (!truth.allFinite() || !estimate.allFinite()) return Status::Error("scores: non-finite values in the tracks");
  const double frames = static_cast<double>(truth.rows());
  const Eigen::RowVectorXd mean = truth.colwise().mean();
  const Eigen::RowVectorXd mean_est = estimate.colwise().mean();
  const Eigen::MatrixXd centred = truth.rowwise() - mean;
  const Eigen::MatrixXd centred_est = estimate.rowwise() - mean_est;
  const Eigen::RowVectorXd sigma = (centred.colwise().squaredNorm() / frames).cwiseSqrt();
  const Eigen::RowVectorXd sigma_est = (centred_est.colwise().squaredNorm() / frames).cwiseSqrt();
  InversionScores scores;
  for (Eigen::Index k = 0; k < truth.cols(); ++k) {
    if (!(sigma[k] > 0) || !(sigma_est[k] > 0)) {
      return Status::Error("scores: visual dimension " + std::to_string(k + 1) + " is constant in the " +
                           (sigma[k] > 0 ? "estimate" : "truth") + ", so ε and ρ are undefined");
    }
    scores.amse += (estimate.col(k) - truth.col(k)).squaredNorm() / (sigma[k] * sigma[k]);
    scores.acc += centred.col(k).dot(centred_est.col(k)) / (sigma[k] * sigma_est[k]);
  }
  const double normaliser = frames * static_cast<double>(truth.cols());
  scores.amse /= normaliser;
  scores.acc /= normaliser;
  return scores;
}

Result<double> pearson_correlation(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& b) {
  if (a.size() != b.size())
    return Status::Error("correlation: tracks of " + std::to_string(a.size()) + " and " + std::to_string(b.size()) + " frames");
  double n = 0, sa = 0, sb = 0;
  for (Eigen::Index t = 0; t < a.size(); ++t) {
    if (!std::isfinite(a(t)) || !std::isfinite(b(t))) continue;
    n += 1;
    sa += a(t);
    sb += b(t);
  }
  if (n < 3) return Status::Error("correlation: " + std::to_string(static_cast<int>(n)) + " shared finite frames, expected at least 3");
  const double ma = sa / n, mb = sb / n;
  double sab = 0, saa = 0, sbb = 0;
  for (Eigen::Index t = 0; t < a.size(); ++t) {
    if (!std::isfinite(a(t)) || !std::isfinite(b(t))) continue;
    sab += (a(t) - ma) * (b(t) - mb);
    saa += (a(t) - ma) * (a(t) - ma);
    sbb += (b(t) - mb) * (b(t) - mb);
  }
  if (!(saa > 0) || !(sbb > 0)) return Status::Error("correlation: a track is constant");
  return sab / std::sqrt(saa * sbb);
}

}  // namespace avhmm
