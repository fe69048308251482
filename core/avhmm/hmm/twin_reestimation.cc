#include "avhmm/hmm/twin_reestimation.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include "avhmm/hmm/forward_backward.h"
#include "avhmm/hmm/gaussian.h"
#include "avhmm/hmm/reestimate.h"

namespace avhmm {

namespace {

// Checks the pairing and lists each clean sequence's copies.
Status pair_twins(const std::vector<Eigen::MatrixXd>& sequences, const std::vector<int>& twin_of, double twin_weight,
                  const GmmHmm& model, std::vector<std::vector<int>>* twins, TwinReestimationReport* report) {
  const int S = static_cast<int>(sequences.size());
  if (static_cast<int>(twin_of.size()) != S)
    return Status::Error("twin re-estimation: " + std::to_string(twin_of.size()) + " twin indices for " +
                         std::to_string(S) + " sequences");
  if (!(twin_weight >= 0) || !std::isfinite(twin_weight))
    return Status::Error("twin re-estimation: twin weight " + std::to_string(twin_weight) + ", expected >= 0");
  AVHMM_RETURN_IF_ERROR(validate(model));
  const int D = model.dim();
  twins->assign(static_cast<size_t>(S), {});
  for (int s = 0; s < S; ++s) {
    if (sequences[static_cast<size_t>(s)].cols() != D)
      return Status::Error("twin re-estimation: sequence " + std::to_string(s) + " has " +
                           std::to_string(sequences[static_cast<size_t>(s)].cols()) + " columns, expected " +
                           std::to_string(D));
    const int c = twin_of[static_cast<size_t>(s)];
    if (c < 0) {
      ++report->clean_sequences;
      continue;
    }
    if (c >= S || twin_of[static_cast<size_t>(c)] >= 0)
      return Status::Error("twin re-estimation: sequence " + std::to_string(s) + " is a copy of " + std::to_string(c) +
                           ", expected a clean sequence");
    if (sequences[static_cast<size_t>(c)].rows() != sequences[static_cast<size_t>(s)].rows())
      return Status::Error("twin re-estimation: sequence " + std::to_string(s) + " has " +
                           std::to_string(sequences[static_cast<size_t>(s)].rows()) + " frames, its clean twin " +
                           std::to_string(sequences[static_cast<size_t>(c)].rows()));
    (*twins)[static_cast<size_t>(c)].push_back(s);
    ++report->twin_sequences;
  }
  if (report->clean_sequences == 0) return Status::Error("twin re-estimation: no clean sequence");
  return Status::Ok();
}

// Mean and per-dimension variance of every frame of `sequences` (the floor's scale).
void global_moments(const std::vector<Eigen::MatrixXd>& sequences, Eigen::VectorXd* center, Eigen::VectorXd* variance) {
  const Eigen::Index D = sequences.front().cols();
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(D), square = Eigen::VectorXd::Zero(D);
  double frames = 0;
  for (const Eigen::MatrixXd& X : sequences) {
    sum += X.colwise().sum().transpose();
    square += X.array().square().colwise().sum().matrix().transpose();
    frames += static_cast<double>(X.rows());
  }
  *center = sum / frames;
  *variance = (square / frames - center->array().square().matrix()).cwiseMax(0.0);
}

// The E-step of one clean sequence: forward-backward and, if gamma is not null, the component
// posteriors γ_t(j,m) [T, N*M].
Result<ForwardBackward> clean_posteriors(const GmmHmm& model, const GaussianCache& cache, const Eigen::MatrixXd& X,
                                         int s, Eigen::MatrixXd* gamma) {
  const int N = model.num_states(), M = model.num_mixtures();
  const Eigen::MatrixXd densities = component_log_densities(cache, X);  // [T, K]
  const Eigen::MatrixXd state_ll = state_log_likelihoods(model, densities);
  auto fb = forward_backward_log(state_ll, model.initial, model.transition);
  if (!fb.ok()) return Status::Error("twin re-estimation, sequence " + std::to_string(s) + ": " + fb.message());
  if (!gamma) return fb;
  // γ_t(j,m) = γ_t(j) · c_jm N_jm(o_t) / b_j(o_t)
  const int T = static_cast<int>(X.rows());
  gamma->resize(T, N * M);
  for (int t = 0; t < T; ++t)
    for (int j = 0; j < N; ++j)
      for (int m = 0; m < M; ++m) {
        const int k = j * M + m;
        const double l = std::log(model.weights(j, m)) + densities(t, k) - state_ll(t, j);
        (*gamma)(t, k) = std::isfinite(l) ? fb->state_posteriors(t, j) * std::exp(l) : 0.0;
      }
  return fb;
}

// Runs the E-step of every clean sequence s under *model and calls visit(s, forward-backward,
// γ) (γ only when with_gamma); sums the log-likelihoods into report.
Status for_each_clean_e_step(const std::vector<Eigen::MatrixXd>& sequences, const std::vector<int>& twin_of,
                             const GmmHmm& model, const BaumWelchOptions& options, bool with_gamma,
                             TwinReestimationReport* report,
                             const std::function<void(size_t, const ForwardBackward&, const Eigen::MatrixXd&)>& visit) {
  auto cache = make_gaussian_cache(model, options.kernel);
  if (!cache.ok()) return cache.status();
  Eigen::MatrixXd gamma;
  for (size_t s = 0; s < sequences.size(); ++s) {
    if (twin_of[s] >= 0) continue;
    auto fb = clean_posteriors(model, *cache, sequences[s], static_cast<int>(s), with_gamma ? &gamma : nullptr);
    if (!fb.ok()) return fb.status();
    report->clean_log_likelihood += fb->log_likelihood;
    visit(s, *fb, gamma);
  }
  return Status::Ok();
}

SufficientStatistics empty_statistics(int N, int K, const Eigen::VectorXd& center, bool full) {
  SufficientStatistics stats;
  const Eigen::Index D = center.size();
  stats.initial = Eigen::VectorXd::Zero(N);
  stats.transitions = Eigen::MatrixXd::Zero(N, N);
  stats.occupancy = Eigen::VectorXd::Zero(K);
  stats.center = center;
  stats.first = Eigen::MatrixXd::Zero(K, D);
  if (full) {
    stats.second.assign(static_cast<size_t>(K), Eigen::MatrixXd::Zero(D, D));
  } else {
    stats.second_diagonal = Eigen::MatrixXd::Zero(K, D);
  }
  return stats;
}

// Adds w · Σ_t g_t (y_t − c) and its outer products to component k.
void accumulate(SufficientStatistics* stats, int k, const Eigen::VectorXd& g, const Eigen::MatrixXd& centred, double w) {
  stats->occupancy(k) += w * g.sum();
  stats->first.row(k) += w * (g.transpose() * centred);
  if (!stats->second.empty()) {
    const Eigen::MatrixXd weighted = centred.array().colwise() * (w * g).array();
    stats->second[static_cast<size_t>(k)].noalias() += weighted.transpose() * centred;
  } else {
    stats->second_diagonal.row(k) += w * (g.transpose() * centred.array().square().matrix());
  }
}

}  // namespace

Result<TwinReestimationReport> reestimate_with_twins(const std::vector<Eigen::MatrixXd>& sequences,
                                                     const std::vector<int>& twin_of, double twin_weight,
                                                     const BaumWelchOptions& options, GmmHmm* model) {
  TwinReestimationReport report;
  std::vector<std::vector<int>> twins;
  AVHMM_RETURN_IF_ERROR(pair_twins(sequences, twin_of, twin_weight, *model, &twins, &report));
  const int N = model->num_states(), K = model->num_components();
  Eigen::VectorXd center, global_variance;
  global_moments(sequences, &center, &global_variance);
  SufficientStatistics stats = empty_statistics(N, K, center, model->covariance_type == CovarianceType::kFull);
  const auto visit = [&](size_t s, const ForwardBackward& fb, const Eigen::MatrixXd& gamma) {
    ++stats.num_sequences;
    stats.initial += fb.state_posteriors.row(0).transpose();
    stats.transitions += fb.transition_counts;
    const Eigen::MatrixXd clean = sequences[s].rowwise() - center.transpose();
    std::vector<Eigen::MatrixXd> copies;
    for (int r : twins[s]) copies.push_back(sequences[static_cast<size_t>(r)].rowwise() - center.transpose());
    for (int k = 0; k < K; ++k) {
      const Eigen::VectorXd g = gamma.col(k);
      if (g.sum() <= 0) continue;
      accumulate(&stats, k, g, clean, 1.0);
      if (twin_weight > 0)
        for (const Eigen::MatrixXd& copy : copies) accumulate(&stats, k, g, copy, twin_weight);
    }
  };
  AVHMM_RETURN_IF_ERROR(for_each_clean_e_step(sequences, twin_of, *model, options, true, &report, visit));
  reestimate(stats, global_variance, options, model, &report.counts);
  AVHMM_RETURN_IF_ERROR(validate(*model));
  return report;
}

Result<TwinReestimationReport> add_condition_components(const std::vector<Eigen::MatrixXd>& sequences,
                                                        const std::vector<int>& twin_of,
                                                        const std::vector<int>& twin_group, double twin_weight,
                                                        const BaumWelchOptions& options, GmmHmm* model) {
  TwinReestimationReport report;
  std::vector<std::vector<int>> twins;
  AVHMM_RETURN_IF_ERROR(pair_twins(sequences, twin_of, twin_weight, *model, &twins, &report));
  if (twin_group.size() != sequences.size())
    return Status::Error("condition components: " + std::to_string(twin_group.size()) + " groups for " +
                         std::to_string(sequences.size()) + " sequences");
  int G = 0;
  for (size_t s = 0; s < sequences.size(); ++s) {
    if (twin_of[s] < 0) continue;
    if (twin_group[s] < 0 || twin_group[s] > 63)
      return Status::Error("condition components: sequence " + std::to_string(s) + " has group " +
                           std::to_string(twin_group[s]) + ", expected 0..63");
    G = std::max(G, twin_group[s] + 1);
  }
  if (G == 0) return report;
  const int N = model->num_states(), M = model->num_mixtures(), D = model->dim();
  const bool full = model->covariance_type == CovarianceType::kFull;
  Eigen::VectorXd center, global_variance;
  global_moments(sequences, &center, &global_variance);
  // One statistics block per group, its "components" the N states.
  std::vector<SufficientStatistics> stats(static_cast<size_t>(G), empty_statistics(N, N, center, full));
  Eigen::VectorXd clean_occupancy = Eigen::VectorXd::Zero(N);
  const auto visit = [&](size_t s, const ForwardBackward& fb, const Eigen::MatrixXd&) {
    clean_occupancy += fb.state_posteriors.colwise().sum().transpose();
    for (int r : twins[s]) {
      const Eigen::MatrixXd copy = sequences[static_cast<size_t>(r)].rowwise() - center.transpose();
      SufficientStatistics& group = stats[static_cast<size_t>(twin_group[static_cast<size_t>(r)])];
      for (int j = 0; j < N; ++j) {
        const Eigen::VectorXd g = fb.state_posteriors.col(j);
        if (g.sum() > 0) accumulate(&group, j, g, copy, 1.0);
      }
    }
  };
  AVHMM_RETURN_IF_ERROR(for_each_clean_e_step(sequences, twin_of, *model, options, false, &report, visit));
  // Each group's Gaussians by the M-step of an N-state, one-mixture model (floors and ridge).
  BaumWelchOptions m_step = options;
  m_step.update = UpdateFlags{};
  m_step.update.initial = m_step.update.transition = m_step.update.weights = false;
  m_step.min_mixture_occupancy = 0;
  std::vector<GmmHmm> fitted;
  for (int g = 0; g < G; ++g) {
    GmmHmm one;
    one.covariance_type = model->covariance_type;
    one.initial = model->initial;
    one.transition = model->transition;
    one.weights = Eigen::MatrixXd::Ones(N, 1);
    one.means = Eigen::MatrixXd::Zero(N, D);
    one.covariances.assign(static_cast<size_t>(N), Eigen::MatrixXd::Identity(D, D));
    for (int j = 0; j < N; ++j) {  // a state the group never reached keeps its first clean Gaussian
      if (stats[static_cast<size_t>(g)].occupancy(j) >= std::max(options.min_mixture_occupancy, 1e-9)) continue;
      stats[static_cast<size_t>(g)].occupancy(j) = 0;
      one.means.row(j) = model->means.row(model->component(j, 0));
      one.covariances[static_cast<size_t>(j)] = model->covariances[static_cast<size_t>(model->component(j, 0))];
    }
    reestimate(stats[static_cast<size_t>(g)], global_variance, m_step, &one, &report.counts);
    fitted.push_back(std::move(one));
  }
  GmmHmm out = *model;
  out.weights.resize(N, M + G);
  out.means.resize(N * (M + G), D);
  out.covariances.assign(static_cast<size_t>(N * (M + G)), Eigen::MatrixXd());
  for (int j = 0; j < N; ++j) {
    double total = clean_occupancy(j);
    for (int g = 0; g < G; ++g) total += twin_weight * stats[static_cast<size_t>(g)].occupancy(j);
    const double clean_share = total > 0 ? clean_occupancy(j) / total : 1.0;
    for (int m = 0; m < M + G; ++m) {
      const int to = j * (M + G) + m;
      if (m < M) {
        out.weights(j, m) = model->weights(j, m) * clean_share;
        out.means.row(to) = model->means.row(model->component(j, m));
        out.covariances[static_cast<size_t>(to)] = model->covariances[static_cast<size_t>(model->component(j, m))];
      } else {
        const GmmHmm& one = fitted[static_cast<size_t>(m - M)];
        out.weights(j, m) = total > 0 ? twin_weight * stats[static_cast<size_t>(m - M)].occupancy(j) / total : 0.0;
        out.means.row(to) = one.means.row(j);
        out.covariances[static_cast<size_t>(to)] = one.covariances[static_cast<size_t>(j)];
      }
    }
  }
  AVHMM_RETURN_IF_ERROR(validate(out));
  *model = std::move(out);
  return report;
}

}  // namespace avhmm
