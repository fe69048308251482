#include "avhmm/hmm/reestimate.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace avhmm {
namespace {

// Raises Σ's diagonal until its Cholesky factorisation succeeds: by the amount that lifts
// the smallest eigenvalue to `target` (one eigen-decomposition), then doubling if rounding
// still defeats it. Returns whether anything was changed.
bool make_positive_definite(double target, Eigen::MatrixXd* sigma) {
  Eigen::LLT<Eigen::MatrixXd> llt(*sigma);
  if (llt.info() == Eigen::Success) return false;
  const double min_eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(*sigma, Eigen::EigenvaluesOnly)
                             .eigenvalues()
                             .minCoeff();
  double lift = std::max(target - min_eig, target);
  for (int attempt = 0; attempt < 60; ++attempt) {
    Eigen::MatrixXd candidate = *sigma;
    candidate.diagonal().array() += lift;
    if (Eigen::LLT<Eigen::MatrixXd>(candidate).info() == Eigen::Success) {
      *sigma = candidate;
      return true;
    }
    lift *= 2;
  }
  assert(false && "covariance could not be made positive definite");
  return true;
}

// Splits live mixture `from` of a state into itself and `to`: ±0.2 σ along its
// highest-variance axis, same covariance, half the weight each (deterministic).
void split_mixture(int state, int from, int to, GmmHmm* model) {
  const int kf = model->component(state, from), kt = model->component(state, to);
  Eigen::Index axis;
  const double var = model->covariances[kf].diagonal().maxCoeff(&axis);
  const double delta = 0.2 * std::sqrt(var);
  model->means.row(kt) = model->means.row(kf);
  model->means(kt, axis) += delta;
  model->means(kf, axis) -= delta;
  model->covariances[kt] = model->covariances[kf];
  model->weights(state, from) *= 0.5;
  model->weights(state, to) = model->weights(state, from);
}

}  // namespace

void reestimate(const SufficientStatistics& stats, const Eigen::VectorXd& global_variance,
                const BaumWelchOptions& options, GmmHmm* model, IterationReport* counts) {
  const int N = model->num_states(), M = model->num_mixtures(), D = model->dim();
  const bool full = model->covariance_type == CovarianceType::kFull;
  const Eigen::VectorXd floor =
      (options.variance_floor * global_variance).cwiseMax(options.min_variance);

  if (options.update.initial && stats.num_sequences > 0) {
    model->initial = stats.initial / stats.initial.sum();  // Σ = number of sequences
  }
  if (options.update.transition) {
    for (int i = 0; i < N; ++i) {
      const double row = stats.transitions.row(i).sum();
      if (row > 0) model->transition.row(i) = stats.transitions.row(i) / row;  // else: never left i
    }
  }

  const double dead = options.min_mixture_occupancy;
  for (int j = 0; j < N; ++j) {
    double state_occupancy = 0;
    for (int m = 0; m < M; ++m) state_occupancy += stats.occupancy[model->component(j, m)];
    if (!(state_occupancy > 0) || state_occupancy < dead) {
      ++counts->dead_states;  // nothing to learn from: keep the state's emission as it is
      continue;
    }
    std::vector<int> dead_mixtures;
    for (int m = 0; m < M; ++m) {
      const int k = model->component(j, m);
      const double occ = stats.occupancy[k];
      if (!(occ > 0) || occ < dead) {
        dead_mixtures.push_back(m);
        continue;
      }
      if (options.update.weights) model->weights(j, m) = occ / state_occupancy;
      const Eigen::RowVectorXd d = stats.first.row(k) / occ;  // E[o] - c
      // e: mean the covariance is taken about (the new one, or the kept one).
      const Eigen::RowVectorXd e =
          options.update.means ? d : Eigen::RowVectorXd(model->means.row(k) - stats.center.transpose());
      if (options.update.means) model->means.row(k) = d + stats.center.transpose();
      if (!options.update.covariances) continue;
      if (full) {
        Eigen::MatrixXd sigma = stats.second[k].selfadjointView<Eigen::Lower>();
        sigma /= occ;
        if (options.update.means) {
          sigma.noalias() -= d.transpose() * d;
        } else {  // E[(o-μ)(o-μ)ᵀ] = E[(o-c)(o-c)ᵀ] - d eᵀ - e dᵀ + e eᵀ
          sigma.noalias() -= d.transpose() * e + e.transpose() * d - e.transpose() * e;
        }
        sigma = 0.5 * (sigma + sigma.transpose()).eval();
        // Floor the estimate first (so that the report says which variances collapsed),
        // then regularise.
        for (int x = 0; x < D; ++x)
          if (!(sigma(x, x) >= floor[x])) {
            sigma(x, x) = floor[x];
            ++counts->floored_variances;
          }
        sigma.diagonal().array() += options.ridge;
        if (make_positive_definite(floor.minCoeff(), &sigma)) ++counts->repaired_covariances;
        model->covariances[k] = sigma;
      } else {
        Eigen::RowVectorXd var = stats.second_diagonal.row(k) / occ;
        var -= options.update.means ? d.cwiseAbs2() : Eigen::RowVectorXd(2 * d.cwiseProduct(e) - e.cwiseAbs2());
        for (int x = 0; x < D; ++x)
          if (!(var[x] >= floor[x])) {
            var[x] = floor[x];
            ++counts->floored_variances;
          }
        model->covariances[k] = var.transpose().asDiagonal();
      }
    }
    // Dead mixtures: re-seed from the heaviest live mixture, or prune (weight 0).
    for (int m : dead_mixtures) {
      if (!options.update.weights) break;  // c is fixed (stage 2): the dead mixture is kept as it is
      if (options.dead_mixtures == DeadMixturePolicy::kPrune) {
        if (model->weights(j, m) > 0) ++counts->pruned_mixtures;
        model->weights(j, m) = 0;
        continue;
      }
      int heaviest = -1;
      for (int h = 0; h < M; ++h) {
        if (std::find(dead_mixtures.begin(), dead_mixtures.end(), h) != dead_mixtures.end()) continue;
        if (heaviest < 0 || model->weights(j, h) > model->weights(j, heaviest)) heaviest = h;
      }
      if (heaviest < 0) break;  // cannot happen: the state has occupancy, so a live mixture
      split_mixture(j, heaviest, m, model);
      ++counts->reseeded_mixtures;
    }
    if (options.update.weights && options.weight_floor > 0) {
      for (int m = 0; m < M; ++m) {
        double& w = model->weights(j, m);
        if (w > 0 && w < options.weight_floor) {  // pruned mixtures (w = 0) stay pruned
          w = options.weight_floor;
          ++counts->floored_weights;
        }
      }
    }
    model->weights.row(j) /= model->weights.row(j).sum();
  }
}

}  // namespace avhmm
