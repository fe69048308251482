// models/FORMAT.md's numpy reader is correct: the python block between its
// "numpy-reader" markers is extracted from the spec, run by /usr/bin/python3 on model files
// written by avhmm, and every array it returns must equal the written values exactly.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "avhmm/io/model_file.h"
#include "random_model.h"

namespace avhmm {
namespace {

using Json = nlohmann::json;
using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

constexpr char kPython[] = "/usr/bin/python3";

std::string numpy_reader_from_spec() {
  std::ifstream in(std::string(AVHMM_SOURCE_DIR) + "/models/FORMAT.md");
  std::stringstream text;
  text << in.rdbuf();
  const std::string spec = text.str();
  const std::size_t begin = spec.find("<!-- numpy-reader:begin -->");
  const std::size_t end = spec.find("<!-- numpy-reader:end -->");
  if (begin == std::string::npos || end == std::string::npos) return {};
  const std::string block = spec.substr(begin, end - begin);
  const std::size_t code = block.find("```python\n");
  const std::size_t code_end = block.rfind("```");
  if (code == std::string::npos || code_end <= code) return {};
  return block.substr(code + 10, code_end - code - 10);
}

// Prints every array of the document as {"path": {"shape": [...], "values": [...]}}.
constexpr char kDriver[] = R"py(
import sys
model = read_avhmm_model(sys.argv[1])
out = {}
def walk(node, path):
    if isinstance(node, np.ndarray):
        out[path] = {"shape": list(node.shape), "values": [float(x) for x in node.ravel()]}
    elif isinstance(node, dict):
        for key, value in node.items():
            walk(value, path + "." + key if path else key)
    elif isinstance(node, list):
        for i, value in enumerate(node):
            walk(value, "%s[%d]" % (path, i))
walk(model, "")
sigma = covariance(model, 1, 1)
out["covariance(1, 1)"] = {"shape": list(sigma.shape), "values": [float(x) for x in sigma.ravel()]}
print(json.dumps(out))
)py";

Result<std::string> run(const std::string& command) {
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return Status::Error("cannot run " + command);
  std::string output;
  char buffer[4096];
  std::size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) output.append(buffer, n);
  if (pclose(pipe) != 0) return Status::Error(command + " failed; output: " + output);
  return output;
}

void expect_array(const Json& arrays, const std::string& path, const Eigen::MatrixXd& expected, bool vector) {
  ASSERT_TRUE(arrays.contains(path)) << path << " not returned by the numpy reader";
  const Json& a = arrays[path];
  const std::vector<std::int64_t> shape = vector ? std::vector<std::int64_t>{expected.size()}
                                                 : std::vector<std::int64_t>{expected.rows(), expected.cols()};
  EXPECT_EQ(a["shape"].get<std::vector<std::int64_t>>(), shape) << path;
  const RowMajor row_major = expected;
  const std::vector<double> values = a["values"].get<std::vector<double>>();
  ASSERT_EQ(values.size(), static_cast<std::size_t>(expected.size())) << path;
  for (std::size_t i = 0; i < values.size(); ++i) EXPECT_EQ(values[i], row_major.data()[i]) << path << " value " << i;
}

class NumpyReader : public ::testing::TestWithParam<CovarianceType> {};

TEST_P(NumpyReader, ReadsWhatAvhmmWrites) {
  if (!std::filesystem::exists(kPython) || std::system("/usr/bin/python3 -c 'import numpy' 2>/dev/null") != 0)
    GTEST_SKIP() << "needs /usr/bin/python3 with numpy";
  const std::string reader = numpy_reader_from_spec();
  ASSERT_FALSE(reader.empty()) << "no numpy-reader block in models/FORMAT.md";

  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("avhmm_format_spec_" + std::to_string(::getpid()) +
                                     (GetParam() == CovarianceType::kFull ? "_full" : "_diagonal"));
  std::filesystem::create_directories(dir);
  const std::string script = (dir / "reader.py").string();
  std::ofstream(script) << reader << kDriver;
  Model model = test::random_model(GetParam(), 3, 2, 2, 1, 2, 77);
  test::add_fap_mapping(model, 77);
  const std::string path = (dir / "model.json").string();
  ASSERT_TRUE(io::write_model_file(path, model).ok());

  const Result<std::string> output = run(std::string(kPython) + " " + script + " " + path);
  ASSERT_TRUE(output.ok()) << output.message();
  const Json arrays = Json::parse(*output, nullptr, false);
  ASSERT_FALSE(arrays.is_discarded()) << *output;

  const GmmHmm& hmm = model.av.hmm;
  expect_array(arrays, "hmm.initial", hmm.initial, true);
  expect_array(arrays, "hmm.transition", hmm.transition, false);
  expect_array(arrays, "hmm.weights", hmm.weights, false);
  expect_array(arrays, "hmm.means", hmm.means, false);
  expect_array(arrays, "covariance(1, 1)", hmm.covariances[hmm.component(1, 1)], false);
  // The stacked array: component k's Σ (or its variances) is slice k.
  const Json& cov = arrays["hmm.covariances"];
  const int d = hmm.dim();
  const std::vector<double> values = cov["values"].get<std::vector<double>>();
  for (int k = 0; k < hmm.num_components(); ++k)
    for (int r = 0; r < d; ++r) {
      if (GetParam() == CovarianceType::kFull) {
        for (int c = 0; c < d; ++c) EXPECT_EQ(values[(k * d + r) * d + c], hmm.covariances[k](r, c));
      } else {
        EXPECT_EQ(values[k * d + r], hmm.covariances[k](r, r));
      }
    }
  expect_array(arrays, "frontend.normalization.mean", model.normalization->mean, true);
  expect_array(arrays, "frontend.normalization.stddev", model.normalization->stddev, true);
  expect_array(arrays, "visual.neutral", model.basis.neutral, true);
  expect_array(arrays, "visual.components", model.basis.components, false);
  expect_array(arrays, "visual.head.positions", model.basis.head.positions, false);
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Covariance, NumpyReader, ::testing::Values(CovarianceType::kFull, CovarianceType::kDiagonal),
                         [](const auto& info) { return info.param == CovarianceType::kFull ? "Full" : "Diagonal"; });

}  // namespace
}  // namespace avhmm
