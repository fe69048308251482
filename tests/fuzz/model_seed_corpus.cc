// Writes the fuzzer's seed corpus into DIR: small valid model files (full and diagonal,
// with and without normalisation, FAP mapping and feature mapping), one fuzzer input each
// (fuzz_input.h).
#include <cstdio>
#include <fstream>
#include <string>

#include "fuzz_input.h"
#include "random_model.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: model_seed_corpus DIR\n");
    return 2;
  }
  int written = 0;
  for (int variant = 0; variant < 10; ++variant) {
    const auto type = variant % 2 ? avhmm::CovarianceType::kDiagonal : avhmm::CovarianceType::kFull;
    avhmm::Model model = avhmm::test::random_model(type, 1 + variant % 3, 1 + variant % 2, 2, variant % 2, 2, variant);
    if (variant & 2) model.normalization.reset();
    if (variant & 4) avhmm::test::add_fap_mapping(model, variant);
    if (variant >= 8) {  // a two-component feature mapping over the 2 cepstra (format version 3)
      avhmm::FeatureMapping m;
      m.weights = Eigen::Vector2d(0.25, 0.75);
      m.means = Eigen::MatrixXd::Identity(2, 2);
      m.variances = Eigen::MatrixXd::Constant(2, 2, 0.5);
      m.offsets = Eigen::MatrixXd::Constant(2, 2, 0.1 * variant);
      model.mapping = m;
    }
    const avhmm::Result<avhmm::SerializedModel> file = avhmm::serialize_model(model);
    if (!file.ok()) {
      std::fprintf(stderr, "model_seed_corpus: seed %d: %s\n", variant, file.message().c_str());
      return 1;
    }
    std::ofstream(std::string(argv[1]) + "/seed_" + std::to_string(variant), std::ios::binary)
        << avhmm::fuzz::join_input(file->json, file->blob);
    ++written;
  }
  std::printf("model_seed_corpus: %d seeds in %s\n", written, argv[1]);
  return 0;
}
