// Random valid models for the model-file tests (and the fuzzer's seed corpus): every array
// filled from a seeded generator, covariances Σ = B Bᵀ + εI so they are positive definite.
#pragma once

#include <random>

#include <Eigen/Core>

#include "avhmm/fap/fap_mapping.h"
#include "avhmm/model/model.h"

namespace avhmm::test {

inline Eigen::MatrixXd random_stochastic(int rows, int cols, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.05, 1.0);
  Eigen::MatrixXd p(rows, cols);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) p(r, c) = u(rng);
    p.row(r) /= p.row(r).sum();
  }
  return p;
}

// o_at has num_ceps·(2·context + 1) dimensions, o_vt `visual_dim` (the basis K).
inline Model random_model(CovarianceType type, int states, int mixtures, int num_ceps, int context, int visual_dim,
                          std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const int audio_dim = num_ceps * (2 * context + 1);
  const int d = audio_dim + visual_dim;
  Model model;
  model.mfcc.num_ceps = num_ceps;
  model.mfcc.dither = 0.5;
  model.mfcc.dither_seed = seed;
  model.context = ContextWindow::symmetric(context);
  FeatureNormalization norm;
  norm.mean = Eigen::VectorXd::NullaryExpr(num_ceps, [&] { return g(rng); });
  norm.stddev = Eigen::VectorXd::NullaryExpr(num_ceps, [&] { return 0.5 + std::abs(g(rng)); });
  model.normalization = norm;

  // visual_dim + 1 marks in 2-D, head reference on the first two.
  VisualBasis& basis = model.basis;
  for (int p = 0; p <= visual_dim; ++p) basis.marks.names.push_back("mark_" + std::to_string(p));
  basis.marks.dim = 2;
  const int face = basis.marks.face_size();
  basis.neutral = Eigen::VectorXd::NullaryExpr(face, [&] { return 100 * g(rng); });
  basis.components = Eigen::MatrixXd::NullaryExpr(face, visual_dim, [&] { return g(rng); });
  basis.head.motion = HeadMotion::kSimilarity;
  basis.head.marks = {0, 1};
  basis.head.positions = Eigen::MatrixXd::NullaryExpr(2, 2, [&] { return 50 * g(rng); });

  model.av.audio_dim = audio_dim;
  GmmHmm& hmm = model.av.hmm;
  hmm.covariance_type = type;
  hmm.initial = random_stochastic(1, states, rng).row(0).transpose();
  hmm.transition = random_stochastic(states, states, rng);
  hmm.weights = random_stochastic(states, mixtures, rng);
  hmm.means = Eigen::MatrixXd::NullaryExpr(states * mixtures, d, [&] { return 3.0 * g(rng); });
  for (int k = 0; k < states * mixtures; ++k) {
    if (type == CovarianceType::kFull) {
      const Eigen::MatrixXd b = Eigen::MatrixXd::NullaryExpr(d, d, [&] { return g(rng); });
      hmm.covariances.push_back(b * b.transpose() + 0.1 * Eigen::MatrixXd::Identity(d, d));
    } else {
      Eigen::VectorXd v = Eigen::VectorXd::NullaryExpr(d, [&] { return 0.1 + std::abs(g(rng)); });
      hmm.covariances.push_back(v.asDiagonal());
    }
  }
  model.provenance.corpus = "synthetic (random_model seed " + std::to_string(seed) + ")";
  model.provenance.seed = seed;
  model.provenance.iterations = 7;
  model.provenance.final_log_likelihood = -12345.678901234567;
  model.provenance.tool_version = "avhmm test";
  model.provenance.date = "2026-12-12T23:00:00Z";
  return model;
}

// Renames the basis's marks to ones with MPEG-4 feature points (7 marks in 2-D, already in
// MPEG-4 axes) and adds their FAP mapping; U keeps its K columns.
inline void add_fap_mapping(Model& model, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const std::vector<std::string> names = {"lip_corner_right", "lip_corner_left", "upper_lip_outer_mid",
                                          "lower_lip_outer_mid", "chin", "nose_base", "upper_lip_inner_mid"};
  VisualBasis& basis = model.basis;
  const int k = basis.num_components();
  basis.marks.names = names;
  basis.marks.dim = 2;
  basis.neutral.resize(14);
  basis.neutral << -25, 26, 0, 0, 0, 0, 0, -24, -24, -18, -30, -60, 0, -21;
  basis.components = Eigen::MatrixXd::NullaryExpr(14, k, [&] { return g(rng); });
  Result<FapMapping> mapping =
      make_fap_mapping(names, 2, AxisMap::mpeg4(2), known_feature_points(names), basis.neutral);
  assert(mapping.ok());
  model.fap = *mapping;
}

}  // namespace avhmm::test
