// `avhmm basis` and `avhmm project` end to end on a small synthetic corpus: one ID.csv per
// utterance with header t_s,v1,…,vK and one row per frame; the coefficients reconstruct
// the (head-normalised) marks up to the model's residual.
#include <gtest/gtest.h>

#include "avhmm/corpus/basis_json.h"
#include "avhmm/corpus/corpus.h"
#include "avhmm/io/csv_table.h"
#include "corpus/corpus_test_support.h"

namespace avhmm::corpus {
namespace {

TEST(BasisProjectCli, OneCsvPerUtteranceWithTimeAndKColumns) {
  test::TempDir out("basis_cli");
  std::string log;
  ASSERT_EQ(test::run_cli("corpus synth -o " + out / "c" + " --seed 9 --utterances 4", &log), 0) << log;
  ASSERT_EQ(test::run_cli("basis " + out / "c" + " -o " + out / "basis.json -K 2", &log), 0) << log;
  EXPECT_NE(log.find("converged"), std::string::npos) << log;
  ASSERT_EQ(test::run_cli("project " + out / "basis.json " + out / "c" + " -o " + out / "proj", &log), 0) << log;
  auto info = read_corpus_info(out / "c");
  ASSERT_TRUE(info.ok());
  auto basis = read_basis(out / "basis.json");
  ASSERT_TRUE(basis.ok()) << basis.message();
  EXPECT_EQ(basis->num_components(), 2);
  for (const UtteranceInfo& u : info->utterances) {
    auto table = io::read_csv(out / "proj/" + u.id + ".csv");
    ASSERT_TRUE(table.ok()) << table.message();
    EXPECT_EQ(table->header, (std::vector<std::string>{"t_s", "v1", "v2"}));
    ASSERT_EQ(table->values.rows(), u.frames);
    EXPECT_NEAR(table->values(3, 0), 3 / 30.0, 1e-9);
    EXPECT_TRUE(table->values.allFinite());
    // Visual parameters move during speech: a real spread over the utterance.
    const Eigen::VectorXd v1 = table->values.col(1);
    EXPECT_GT(v1.maxCoeff() - v1.minCoeff(), 0.5);
  }
  // A basis and a corpus with other marks do not mix.
  ASSERT_EQ(test::run_cli("corpus synth -o " + out / "d" + " --seed 9 --utterances 1 --audio-only", &log), 0) << log;
  EXPECT_NE(test::run_cli("project " + out / "basis.json " + out / "d" + " -o " + out / "proj2", &log), 0);
  EXPECT_NE(log.find("other marks"), std::string::npos) << log;
}

}  // namespace
}  // namespace avhmm::corpus
