// The "hmm" section: the joint AV-HMM's sizes and arrays (π, A, c, μ, Σ). Full covariances
// are stored as [N*M, D, D], diagonal ones as their variances [N*M, D].
#include <cmath>
#include <cstdio>
#include <string>

#include "avhmm/common/json_fields.h"
#include "avhmm/hmm/gaussian.h"
#include "avhmm/inversion/trajectory.h"
#include "avhmm/model/sections.h"

namespace avhmm::model_sections {
namespace {

using model_json::read_int;
using model_json::read_string;

constexpr char kSection[] = "hmm";
// Generous bounds that keep sizes meaningful; the blob's length bounds the arrays anyway.
constexpr std::int64_t kMaxStates = 10000;
constexpr std::int64_t kMaxMixtures = 10000;
constexpr std::int64_t kMaxDim = 100000;

const char* covariance_name(CovarianceType type) {
  return type == CovarianceType::kFull ? "full" : "diagonal";
}

}  // namespace

Status validate_hmm(const AvHmm& av) {
  // The HMM's own checks (shapes, stochastic rows, symmetric PD covariances) are the hmm
  // area's; only the audio/visual split is the model file's.
  const Status hmm = validate(av.hmm);
  if (!hmm.ok()) return Status::Error("hmm." + hmm.message());
  const int d = av.hmm.dim();
  if (av.audio_dim < 1 || av.audio_dim >= d)
    return Status::Error("hmm.audio_dim is " + std::to_string(av.audio_dim) + ", expected 1 .. D-1 = " +
                         std::to_string(d - 1) + " (the rest of D = " + std::to_string(d) + " is visual)");
  if (av.visual_deltas < 0 || av.visual_deltas > kMaxVisualDeltas || av.visual_dim() % (1 + av.visual_deltas) != 0)
    return Status::Error("hmm.visual_deltas is " + std::to_string(av.visual_deltas) + ", expected 0.." +
                         std::to_string(kMaxVisualDeltas) + " with hmm.visual_dim " + std::to_string(av.visual_dim()) +
                         " a multiple of 1 + visual_deltas");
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
  // Written only when used, so a model without deltas is the version-1 file it always was.
  if (av.visual_deltas > 0) s["visual_deltas"] = av.visual_deltas;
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
  if (section.contains("visual_deltas")) {
    Result<std::int64_t> deltas = read_int(section, kSection, "visual_deltas", 0, kMaxVisualDeltas);
    if (!deltas.ok()) return deltas.status();
    if (*visual_dim % (1 + *deltas) != 0)
      return Status::Error("hmm.visual_dim " + std::to_string(*visual_dim) + " is not a multiple of 1 + hmm.visual_deltas = " +
                           std::to_string(1 + *deltas) + " (the track and its deltas)");
    av.visual_deltas = static_cast<int>(*deltas);
  }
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
