// `avhmm train --kernel`: the flag reaches Baum-Welch (on a CPU with AVX2+FMA the portable
// kernel's model differs from the default's in its last bits, and only there; AVX-512 gives
// AVX2's bits), and a kernel
// the CPU lacks or a misspelt one is a clear error.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "avhmm/hmm/gaussian_projection.h"
#include "cli_runner.h"

namespace avhmm {
namespace {

double final_log_likelihood(const std::string& model_json) {
  const auto json = nlohmann::json::parse(test::read_file_bytes(model_json), nullptr, false);
  return json.is_discarded() ? 0.0 : json["provenance"]["final_log_likelihood"].get<double>();
}

TEST(TrainKernel, PortableAndDefaultKernelsTrainTheSameModelToRounding) {
  const std::string dir = test::make_temp_dir("train_kernel");
  const auto corpus = test::run_cli("corpus synth -o " + dir + "/c --seed 3 --utterances 6");
  ASSERT_EQ(corpus.exit_code, 0) << corpus.output;
  const std::string train = "train " + dir + "/c --states 2 --mixtures 1 --covariance full --iterations 3 -q";
  const auto portable = test::run_cli(train + " -o " + dir + "/portable.json --kernel portable");
  ASSERT_EQ(portable.exit_code, 0) << portable.output;
  const auto fastest = test::run_cli(train + " -o " + dir + "/auto.json");
  ASSERT_EQ(fastest.exit_code, 0) << fastest.output;

  const double ll_portable = final_log_likelihood(dir + "/portable.json");
  const double ll_auto = final_log_likelihood(dir + "/auto.json");
  ASSERT_LT(ll_portable, 0);
  EXPECT_NEAR(ll_auto, ll_portable, 1e-9 * std::abs(ll_portable));
  const bool same_bits = test::read_file_bytes(dir + "/portable.bin") == test::read_file_bytes(dir + "/auto.bin");
  EXPECT_EQ(same_bits, fastest_projection_kernel() == ProjectionKernel::kPortable)
      << "the default kernel here is " << projection_kernel_name(fastest_projection_kernel());

  const auto avx2 = test::run_cli(train + " -o " + dir + "/avx2.json --kernel avx2");
  if (projection_kernel_supported(ProjectionKernel::kAvx2Fma)) {
    ASSERT_EQ(avx2.exit_code, 0) << avx2.output;
    EXPECT_EQ(test::read_file_bytes(dir + "/avx2.bin"), test::read_file_bytes(dir + "/auto.bin"));
  } else {
    EXPECT_NE(avx2.exit_code, 0);
    EXPECT_NE(avx2.output.find("this CPU has no AVX2+FMA"), std::string::npos) << avx2.output;
  }
  // AVX-512 is AVX2's arithmetic in wider registers: the same model, bit for bit.
  const auto avx512 = test::run_cli(train + " -o " + dir + "/avx512.json --kernel avx512");
  if (projection_kernel_supported(ProjectionKernel::kAvx512)) {
    ASSERT_EQ(avx512.exit_code, 0) << avx512.output;
    EXPECT_EQ(test::read_file_bytes(dir + "/avx512.bin"), test::read_file_bytes(dir + "/avx2.bin"));
  } else {
    EXPECT_NE(avx512.exit_code, 0);
    EXPECT_NE(avx512.output.find("this CPU has no AVX-512F"), std::string::npos) << avx512.output;
  }
  const auto misspelt = test::run_cli(train + " -o " + dir + "/x.json --kernel avx1024");
  EXPECT_NE(misspelt.exit_code, 0);
  EXPECT_NE(misspelt.output.find("--kernel"), std::string::npos) << misspelt.output;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace avhmm
