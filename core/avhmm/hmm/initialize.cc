#include "avhmm/hmm/initialize.h"

#include <limits>
#include <string>

#include "avhmm/common/random.h"

namespace avhmm {
namespace {

// Squared distances [T, k] by ‖x‖² - 2 x·c + ‖c‖² (one matrix product).
Eigen::MatrixXd squared_distances(const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::MatrixXd& centers) {
  Eigen::MatrixXd d = -2.0 * X * centers.transpose();
  d.colwise() += X.rowwise().squaredNorm();
  d.rowwise() += centers.rowwise().squaredNorm().transpose();
  return d.cwiseMax(0.0);
}

Eigen::MatrixXd select_rows(const Eigen::Ref<const Eigen::MatrixXd>& X, const std::vector<int>& rows) {
  Eigen::MatrixXd out(rows.size(), X.cols());
  for (size_t i = 0; i < rows.size(); ++i) out.row(i) = X.row(rows[i]);
  return out;
}

}  // namespace

KMeansResult kmeans(const Eigen::Ref<const Eigen::MatrixXd>& X, int k, std::uint64_t seed, int max_iterations) {
  const Eigen::Index T = X.rows();
  assert(k >= 1 && k <= T);
  Random random(seed);
  KMeansResult r;
  r.centers.resize(k, X.cols());
  // k-means++: each next centre drawn with probability ∝ squared distance to the nearest one.
  r.centers.row(0) = X.row(static_cast<Eigen::Index>(random.below(T)));
  Eigen::VectorXd nearest = (X.rowwise() - r.centers.row(0)).rowwise().squaredNorm();
  for (int c = 1; c < k; ++c) {
    const double total = nearest.sum();
    Eigen::Index pick = T - 1;
    if (total > 0) {
      double u = random.uniform() * total;
      for (Eigen::Index t = 0; t < T; ++t) {
        u -= nearest[t];
        if (u < 0) {
          pick = t;
          break;
        }
      }
    } else {
      pick = static_cast<Eigen::Index>(random.below(T));  // every frame sits on a centre
    }
    r.centers.row(c) = X.row(pick);
    nearest = nearest.cwiseMin((X.rowwise() - r.centers.row(c)).rowwise().squaredNorm());
  }
  r.assignment.assign(T, -1);
  for (int it = 0; it < max_iterations; ++it) {
    const Eigen::MatrixXd d = squared_distances(X, r.centers);
    bool changed = false;
    for (Eigen::Index t = 0; t < T; ++t) {
      Eigen::Index best;
      d.row(t).minCoeff(&best);
      if (r.assignment[t] != best) changed = true;
      r.assignment[t] = static_cast<int>(best);
    }
    if (!changed) break;
    Eigen::MatrixXd sums = Eigen::MatrixXd::Zero(k, X.cols());
    Eigen::VectorXi counts = Eigen::VectorXi::Zero(k);
    for (Eigen::Index t = 0; t < T; ++t) {
      sums.row(r.assignment[t]) += X.row(t);
      ++counts[r.assignment[t]];
    }
    for (int c = 0; c < k; ++c) {
      if (counts[c] > 0) {
        r.centers.row(c) = sums.row(c) / counts[c];
        continue;
      }
      // Empty cluster: move it to the frame farthest from its own centre.
      Eigen::Index far = 0;
      double worst = -1;
      for (Eigen::Index t = 0; t < T; ++t)
        if (d(t, r.assignment[t]) > worst) worst = d(t, r.assignment[t]), far = t;
      r.centers.row(c) = X.row(far);
    }
  }
  return r;
}

Result<GmmHmm> initialize_model(const std::vector<Eigen::MatrixXd>& sequences, int num_states,
                                int num_mixtures, CovarianceType type, std::uint64_t seed,
                                const InitializationOptions& options) {
  if (num_states < 1 || num_mixtures < 1)
    return Status::Error("initialize_model: N = " + std::to_string(num_states) + ", M = " +
                         std::to_string(num_mixtures) + ", expected both >= 1");
  Eigen::Index T = 0;
  for (const auto& s : sequences) T += s.rows();
  if (sequences.empty() || T == 0) return Status::Error("initialize_model: no frames");
  const Eigen::Index D = sequences.front().cols();
  Eigen::MatrixXd X(T, D);
  Eigen::Index row = 0;
  for (size_t s = 0; s < sequences.size(); ++s) {
    if (sequences[s].cols() != D)
      return Status::Error("initialize_model: sequence " + std::to_string(s) + " has " +
                           std::to_string(sequences[s].cols()) + " dimensions, expected " + std::to_string(D));
    if (!sequences[s].allFinite())
      return Status::Error("initialize_model: sequence " + std::to_string(s) + " has a NaN or infinite value");
    X.middleRows(row, sequences[s].rows()) = sequences[s];
    row += sequences[s].rows();
  }
  const int N = num_states, M = num_mixtures;
  GmmHmm model;
  model.covariance_type = type;
  model.initial = Eigen::VectorXd::Constant(N, 1.0 / N);
  model.transition = Eigen::MatrixXd::Constant(N, N, 1.0 / N);
  model.weights.resize(N, M);
  model.means.resize(N * M, D);
  model.covariances.assign(N * M, Eigen::MatrixXd());

  const int k_states = static_cast<int>(std::min<Eigen::Index>(N, T));
  const KMeansResult states = kmeans(X, k_states, seed, options.kmeans_iterations);
  for (int j = 0; j < N; ++j) {
    std::vector<int> rows;
    for (Eigen::Index t = 0; t < T; ++t)
      if (states.assignment[t] == j) rows.push_back(static_cast<int>(t));
    if (static_cast<int>(rows.size()) < M) {  // too few frames (or N > T): use them all
      rows.resize(T);
      for (Eigen::Index t = 0; t < T; ++t) rows[t] = static_cast<int>(t);
    }
    const Eigen::MatrixXd Xj = select_rows(X, rows);
    const KMeansResult mixtures = kmeans(Xj, M, seed + 1 + j, options.kmeans_iterations);
    for (int m = 0; m < M; ++m) {
      std::vector<int> sub;
      for (size_t i = 0; i < rows.size(); ++i)
        if (mixtures.assignment[i] == m) sub.push_back(static_cast<int>(i));
      if (sub.size() < 2) {  // a singleton cannot give a covariance: take the state's
        sub.resize(rows.size());
        for (size_t i = 0; i < rows.size(); ++i) sub[i] = static_cast<int>(i);
      }
      const Eigen::MatrixXd Xm = select_rows(Xj, sub);
      const Eigen::RowVectorXd mean = Xm.colwise().mean();
      const Eigen::MatrixXd centered = Xm.rowwise() - mean;
      const int k = model.component(j, m);
      model.weights(j, m) = static_cast<double>(sub.size());
      model.means.row(k) = mean;
      if (type == CovarianceType::kFull) {
        Eigen::MatrixXd cov = (centered.transpose() * centered) / static_cast<double>(sub.size());
        cov.diagonal().array() += options.regularization;
        model.covariances[k] = cov;
      } else {
        const Eigen::VectorXd var =
            centered.colwise().squaredNorm().transpose() / static_cast<double>(sub.size());
        model.covariances[k] = (var.array() + options.regularization).matrix().asDiagonal();
      }
    }
    model.weights.row(j) /= model.weights.row(j).sum();
  }
  return model;
}

}  // namespace avhmm
