// The "hmm" section: the joint AV-HMM's sizes and arrays (π, A, c, μ, Σ). Full covariances
// are stored as [N*M, D, D], diagonal ones as their variances [N*M, D].
#include <cmath>
#include <cstdio>
#include <string>

#include <Eigen/Cholesky>

#include "avhmm/model/json_fields.h"
#include "avhmm/model/sections.h"

namespace avhmm::model_sections {
namespace {

using model_json::read_int;
using model_json::read_string;

constexpr char kSection[] = "hmm";
// A row of probabilities may be off 1 by this much (rounding in training, float peers).
constexpr double kSumTolerance = 1e-6;
// Full covariances must be symmetric to this relative tolerance: |Σ_rc − Σ_cr| ≤ tol·√(Σ_rr Σ_cc).
constexpr double kSymmetryTolerance = 1e-9;
// Generous bounds that keep sizes meaningful; the blob's length bounds the arrays anyway.
constexpr std::int64_t kMaxStates = 10000;
constexpr std::int64_t kMaxMixtures = 10000;
constexpr std::int64_t kMaxDim = 100000;

std::string number(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.10g", x);
  return buffer;
}

const char* covariance_name(CovarianceType type) {
  return type == CovarianceType::kFull ? "full" : "diagonal";
}

std::string component_name(const GmmHmm& hmm, int k) {
  return "hmm.covariances[" + std::to_string(k) + "] (state " + std::to_string(k / hmm.num_mixtures()) +
         ", mixture " + std::to_string(k % hmm.num_mixtures()) + ")";
}

// Every entry in [0, 1] and each row summing to 1; `what` names the array and its rows.
Status check_stochastic_rows(const Eigen::MatrixXd& p, const std::string& name, bool single_row) {
  for (int r = 0; r < p.rows(); ++r) {
    for (int c = 0; c < p.cols(); ++c) {
      const double x = p(r, c);
      if (!(x >= 0 && x <= 1))
        return Status::Error(name + (single_row ? "[" + std::to_string(c) + "]"
                                                : "[" + std::to_string(r) + ", " + std::to_string(c) + "]") +
                             " is " + number(x) + ", expected a probability in [0, 1]");
    }
    const double sum = p.row(r).sum();
    if (!(std::abs(sum - 1) <= kSumTolerance))
      return Status::Error(name + (single_row ? "" : " row " + std::to_string(r)) + " sums to " + number(sum) +
                           ", expected 1");
  }
  return Status::Ok();
}

Status check_covariance(const GmmHmm& hmm, int k) {
  const Eigen::MatrixXd& s = hmm.covariances[k];
  const int d = hmm.dim();
  if (s.rows() != d || s.cols() != d)
    return Status::Error(component_name(hmm, k) + " is " + std::to_string(s.rows()) + "×" + std::to_string(s.cols()) +
                         ", expected " + std::to_string(d) + "×" + std::to_string(d));
  for (int r = 0; r < d; ++r)
    for (int c = 0; c < d; ++c)
      if (!std::isfinite(s(r, c)))
        return Status::Error(component_name(hmm, k) + "[" + std::to_string(r) + ", " + std::to_string(c) +
                             "] is not finite");
  if (hmm.covariance_type == CovarianceType::kDiagonal) {
    for (int r = 0; r < d; ++r) {
      if (!(s(r, r) > 0))
        return Status::Error(component_name(hmm, k) + " variance " + std::to_string(r) + " is " + number(s(r, r)) +
                             ", expected > 0 (not positive definite)");
      for (int c = 0; c < d; ++c)
        if (c != r && s(r, c) != 0)
          return Status::Error(component_name(hmm, k) + " is diagonal but entry [" + std::to_string(r) + ", " +
                               std::to_string(c) + "] is " + number(s(r, c)));
    }
    return Status::Ok();
  }
  for (int r = 0; r < d; ++r)
    for (int c = r + 1; c < d; ++c)
      if (!(std::abs(s(r, c) - s(c, r)) <= kSymmetryTolerance * std::sqrt(std::abs(s(r, r) * s(c, c)))))
        return Status::Error(component_name(hmm, k) + " is not symmetric: [" + std::to_string(r) + ", " +
                             std::to_string(c) + "] = " + number(s(r, c)) + " but [" + std::to_string(c) + ", " +
                             std::to_string(r) + "] = " + number(s(c, r)));
  const Eigen::LLT<Eigen::MatrixXd> llt(s);
  if (llt.info() != Eigen::Success)
    return Status::Error(component_name(hmm, k) + " is not positive definite (its Cholesky factorisation fails)");
  return Status::Ok();
}

}  // namespace

Status validate_hmm(const AvHmm& av) {
  const GmmHmm& hmm = av.hmm;
  const int n = hmm.num_states();
  const int m = hmm.num_mixtures();
  const int d = hmm.dim();
  if (n < 1) return Status::Error("hmm.states is " + std::to_string(n) + ", expected at least 1");
  if (m < 1) return Status::Error("hmm.mixtures is " + std::to_string(m) + ", expected at least 1");
  if (d < 1) return Status::Error("hmm.dim is " + std::to_string(d) + ", expected at least 1");
  if (hmm.transition.rows() != n || hmm.transition.cols() != n)
    return Status::Error("hmm.transition is " + std::to_string(hmm.transition.rows()) + "×" +
                         std::to_string(hmm.transition.cols()) + ", expected N×N with N = " + std::to_string(n));
  if (hmm.weights.rows() != n)
    return Status::Error("hmm.weights has " + std::to_string(hmm.weights.rows()) + " rows, expected N = " +
                         std::to_string(n));
  if (hmm.means.rows() != n * m)
    return Status::Error("hmm.means has " + std::to_string(hmm.means.rows()) + " rows, expected N*M = " +
                         std::to_string(n * m));
  if (static_cast<int>(hmm.covariances.size()) != n * m)
    return Status::Error("hmm.covariances has " + std::to_string(hmm.covariances.size()) +
                         " matrices, expected N*M = " + std::to_string(n * m));
  if (av.audio_dim < 1 || av.audio_dim >= d)
    return Status::Error("hmm.audio_dim is " + std::to_string(av.audio_dim) + ", expected 1 .. D-1 = " +
                         std::to_string(d - 1) + " (the rest of D = " + std::to_string(d) + " is visual)");
  if (!hmm.means.allFinite()) return Status::Error("hmm.means has a non-finite entry");
  AVHMM_RETURN_IF_ERROR(check_stochastic_rows(hmm.initial.transpose(), "hmm.initial", true));
  AVHMM_RETURN_IF_ERROR(check_stochastic_rows(hmm.transition, "hmm.transition", false));
  AVHMM_RETURN_IF_ERROR(check_stochastic_rows(hmm.weights, "hmm.weights", false));
  for (int k = 0; k < n * m; ++k) AVHMM_RETURN_IF_ERROR(check_covariance(hmm, k));
  return Status::Ok();
}

Json write_hmm(const AvHmm& av, BlobWriter& blob) {
  const GmmHmm& hmm = av.hmm;
  Json s = Json::object();
  s["states"] = hmm.num_states();
  s["mixtures"] = hmm.num_mixtures();
  s["covariance"] = covariance_name(hmm.covariance_type);
  s["dim"] = hmm.dim();
  s["audio_dim"] = av.audio_dim;
  s["visual_dim"] = av.visual_dim();
  s["initial"] = blob.add_vector(hmm.initial);
  s["transition"] = blob.add_matrix(hmm.transition);
  s["weights"] = blob.add_matrix(hmm.weights);
  s["means"] = blob.add_matrix(hmm.means);
  s["covariances"] = hmm.covariance_type == CovarianceType::kFull
                         ? blob.add_matrices(hmm.covariances, hmm.dim(), hmm.dim())
                         : blob.add_diagonals(hmm.covariances, hmm.dim());
  return s;
}

Result<AvHmm> read_hmm(const Json& section, const BlobReader& blob) {
  AVHMM_RETURN_IF_ERROR(model_json::expect_object(section, kSection));
  Result<std::int64_t> n = read_int(section, kSection, "states", 1, kMaxStates);
  if (!n.ok()) return n.status();
  Result<std::int64_t> m = read_int(section, kSection, "mixtures", 1, kMaxMixtures);
  if (!m.ok()) return m.status();
  Result<std::int64_t> d = read_int(section, kSection, "dim", 1, kMaxDim);
  if (!d.ok()) return d.status();
  Result<std::int64_t> audio_dim = read_int(section, kSection, "audio_dim", 1, *d - 1 < 1 ? 1 : *d - 1);
  if (!audio_dim.ok()) return audio_dim.status();
  Result<std::int64_t> visual_dim = read_int(section, kSection, "visual_dim", 0, kMaxDim);
  if (!visual_dim.ok()) return visual_dim.status();
  if (*audio_dim + *visual_dim != *d)
    return Status::Error("hmm.audio_dim " + std::to_string(*audio_dim) + " + hmm.visual_dim " +
                         std::to_string(*visual_dim) + " is not hmm.dim " + std::to_string(*d));
  Result<std::string> type = read_string(section, kSection, "covariance");
  if (!type.ok()) return type.status();
  if (*type != "full" && *type != "diagonal")
    return Status::Error("hmm.covariance is \"" + *type + "\", expected \"full\" or \"diagonal\"");

  AvHmm av;
  av.audio_dim = static_cast<int>(*audio_dim);
  GmmHmm& hmm = av.hmm;
  hmm.covariance_type = *type == "full" ? CovarianceType::kFull : CovarianceType::kDiagonal;
  const std::int64_t k = *n * *m;

  Result<Eigen::VectorXd> initial = blob.read_vector(section, kSection, "initial", *n, "N");
  if (!initial.ok()) return initial.status();
  hmm.initial = std::move(*initial);
  Result<Eigen::MatrixXd> transition = blob.read_matrix(section, kSection, "transition", *n, *n, "N, N");
  if (!transition.ok()) return transition.status();
  hmm.transition = std::move(*transition);
  Result<Eigen::MatrixXd> weights = blob.read_matrix(section, kSection, "weights", *n, *m, "N, M");
  if (!weights.ok()) return weights.status();
  hmm.weights = std::move(*weights);
  Result<Eigen::MatrixXd> means = blob.read_matrix(section, kSection, "means", k, *d, "N*M, D");
  if (!means.ok()) return means.status();
  hmm.means = std::move(*means);

  const bool full = hmm.covariance_type == CovarianceType::kFull;
  Result<std::vector<double>> cov =
      full ? blob.read(section, kSection, "covariances", {k, *d, *d}, "N*M, D, D for full covariances")
           : blob.read(section, kSection, "covariances", {k, *d}, "N*M, D variances for diagonal covariances");
  if (!cov.ok()) return cov.status();
  hmm.covariances.reserve(k);
  const double* p = cov->data();
  for (std::int64_t c = 0; c < k; ++c) {
    Eigen::MatrixXd s = Eigen::MatrixXd::Zero(*d, *d);
    for (std::int64_t r = 0; r < *d; ++r) {
      if (full) {
        for (std::int64_t col = 0; col < *d; ++col) s(r, col) = *p++;
      } else {
        s(r, r) = *p++;
      }
    }
    hmm.covariances.push_back(std::move(s));
  }
  return av;
}

}  // namespace avhmm::model_sections
