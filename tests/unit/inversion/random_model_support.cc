#include "inversion/random_model_support.h"

#include <random>

namespace avhmm::test {

AvHmm random_av_hmm(int num_states, int num_mixtures, int audio_dim, int visual_dim, CovarianceType type,
                    uint64_t seed) {
  std::mt19937_64 engine(seed);
  std::uniform_real_distribution<double> uniform(0.2, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int dim = audio_dim + visual_dim;
  AvHmm av;
  av.audio_dim = audio_dim;
  GmmHmm& hmm = av.hmm;
  hmm.covariance_type = type;
  hmm.initial = Eigen::VectorXd::NullaryExpr(num_states, [&] { return uniform(engine); });
  hmm.initial /= hmm.initial.sum();
  hmm.transition = Eigen::MatrixXd::NullaryExpr(num_states, num_states, [&] { return uniform(engine); });
  hmm.transition.diagonal().array() += 2.0;  // speech-like: states persist
  for (int j = 0; j < num_states; ++j) hmm.transition.row(j) /= hmm.transition.row(j).sum();
  hmm.weights = Eigen::MatrixXd::NullaryExpr(num_states, num_mixtures, [&] { return uniform(engine); });
  for (int j = 0; j < num_states; ++j) hmm.weights.row(j) /= hmm.weights.row(j).sum();
  hmm.means = Eigen::MatrixXd::NullaryExpr(num_states * num_mixtures, dim, [&] { return 1.5 * normal(engine); });
  for (int c = 0; c < num_states * num_mixtures; ++c) {
    Eigen::MatrixXd sigma;
    if (type == CovarianceType::kFull) {
      const Eigen::MatrixXd a = Eigen::MatrixXd::NullaryExpr(dim, dim, [&] { return normal(engine); });
      sigma = a * a.transpose() / dim + 0.3 * Eigen::MatrixXd::Identity(dim, dim);
    } else {
      sigma = Eigen::VectorXd::NullaryExpr(dim, [&] { return uniform(engine) + 0.2; }).asDiagonal();
    }
    hmm.covariances.push_back(sigma);
  }
  return av;
}

Eigen::MatrixXd random_audio(const AvHmm& model, int num_frames, uint64_t seed) {
  std::mt19937_64 engine(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_int_distribution<int> pick(0, model.hmm.num_components() - 1);
  Eigen::MatrixXd audio(num_frames, model.audio_dim);
  int component = pick(engine);
  for (int t = 0; t < num_frames; ++t) {
    if (t % 7 == 0) component = pick(engine);  // segments, as speech has
    for (int i = 0; i < model.audio_dim; ++i) {
      audio(t, i) = model.hmm.means(component, i) + 0.8 * normal(engine);
    }
  }
  return audio;
}

}  // namespace avhmm::test
