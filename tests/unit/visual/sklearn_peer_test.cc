// FastICA against scikit-learn (../shared/peers/ica_sklearn.py) on real data: the
// deformations of imported GRID marks (head-normalised, per-utterance neutral faces),
// PCA to K = 2 and K = 6. Every component of ours must match one of sklearn's with
// |correlation| ≥ 0.99 (sign and order are free in ICA). Both run to a tight tolerance:
// with scikit-learn's default 1e-4 either side may stop early at a seed-dependent point
// (sklearn's own seeds 0 and 1 then agree only to |corr| 0.64 on K = 6).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "avhmm/corpus/corpus_faces.h"
#include "avhmm/corpus/importers.h"
#include "avhmm/io/atomic_file.h"
#include "avhmm/io/csv_table.h"
#include "avhmm/visual/visual_basis.h"
#include "test_support.h"

namespace avhmm {
namespace {

namespace fs = std::filesystem;

bool sklearn_available() { return std::system("/usr/bin/python3 -c 'import sklearn' >/dev/null 2>&1") == 0; }

class SklearnPeer : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (test::shared_dir().empty() || !fs::exists(test::shared_dir() + "/data/grid_s1")) return;
    dir_ = new std::string(fs::temp_directory_path() / ("avhmm_ica_peer_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    corpus::GridImportOptions options;
    options.limit = 40;  // 3000 frames: seconds for both sides
    corpus::ImportReport report;
    const Status s = corpus::import_grid(test::shared_dir() + "/data/grid_s1", *dir_ + "/grid", false, options, &report);
    ASSERT_TRUE(s.ok()) << s.message();
    auto info = corpus::read_corpus_info(*dir_ + "/grid");
    ASSERT_TRUE(info.ok()) << info.message();
    auto faces = corpus::load_corpus_faces(*dir_ + "/grid", *info, nullptr);
    ASSERT_TRUE(faces.ok()) << faces.message();
    const Eigen::MatrixXd all = corpus::stacked_deformations(*faces);
    std::vector<Eigen::Index> rows;
    for (Eigen::Index t = 0; t < all.rows(); ++t)
      if (all.row(t).allFinite()) rows.push_back(t);
    deformations_ = new Eigen::MatrixXd(rows.size(), all.cols());
    for (size_t i = 0; i < rows.size(); ++i) deformations_->row(i) = all.row(rows[i]);
    marks_ = new MarkLayout(info->marks);
    // The peer reads a header-less numeric CSV.
    io::CsvTable table;
    table.values = *deformations_;
    std::string text = io::format_csv(table);
    text = text.substr(text.find('\n') + 1);
    ASSERT_TRUE(io::write_file_atomic(*dir_ + "/deformations.csv", text).ok());
  }
  static void TearDownTestSuite() {
    if (dir_ && !std::getenv("AVHMM_KEEP_TEST_FILES")) fs::remove_all(*dir_);
    delete dir_;
    delete deformations_;
    delete marks_;
    dir_ = nullptr;
  }

  void compare(int k) {
    AVHMM_REQUIRE_SHARED("peers/ica_sklearn.py");
    AVHMM_REQUIRE_SHARED("data/grid_s1");
    if (!sklearn_available()) GTEST_SKIP() << "/usr/bin/python3 has no sklearn (apt-get install python3-sklearn)";
    ASSERT_NE(deformations_, nullptr);
    const std::string out = *dir_ + "/peer_K" + std::to_string(k);
    const std::string command = "/usr/bin/python3 " + test::shared_dir() + "/peers/ica_sklearn.py " + *dir_ +
                                "/deformations.csv " + std::to_string(k) +
                                " --tol 1e-10 --max-iter 5000 --outdir " + out + " > " + out +
                                ".log 2>&1";
    ASSERT_EQ(std::system(command.c_str()), 0) << command << "\n" << io::read_file(out + ".log").value();
    auto peer = io::read_csv(out + "/sources.csv");  // no header: the first row becomes the header
    ASSERT_TRUE(peer.ok()) << peer.message();

    VisualBasisOptions options;
    options.num_components = k;
    VisualBasisReport report;
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(marks_->face_size());
    auto basis = build_visual_basis(*marks_, {}, zero, *deformations_, options, &report);
    ASSERT_TRUE(basis.ok()) << basis.message();
    auto ours = fit_coefficients(*basis, *deformations_, zero);
    ASSERT_TRUE(ours.ok()) << ours.message();
    // Peer sources: drop the row that read_csv took as the header.
    const Eigen::MatrixXd theirs = peer->values;
    ASSERT_EQ(theirs.rows() + 1, ours->rows());
    ASSERT_EQ(theirs.cols(), k);
    const Eigen::MatrixXd a = ours->bottomRows(theirs.rows());
    auto standardise = [](Eigen::MatrixXd m) {
      m = m.rowwise() - m.colwise().mean();
      const Eigen::RowVectorXd sd = (m.array().square().colwise().mean()).sqrt();
      return Eigen::MatrixXd(m.array().rowwise() / sd.array());
    };
    const Eigen::MatrixXd corr = standardise(a).transpose() * standardise(theirs) / static_cast<double>(a.rows());
    std::string summary;
    for (int i = 0; i < k; ++i) {
      const double best = corr.row(i).cwiseAbs().maxCoeff();
      summary += " " + std::to_string(best);
      EXPECT_GE(best, 0.99) << "component " << i << " |corr| row: " << corr.row(i);
    }
    std::cerr << "K=" << k << " ours " << (report.ica_converged ? "converged" : "NOT converged") << " in "
              << report.ica_iterations << " it.; best |corr| with sklearn:" << summary << "\n";
  }

  static std::string* dir_;
  static Eigen::MatrixXd* deformations_;
  static MarkLayout* marks_;
};
std::string* SklearnPeer::dir_ = nullptr;
Eigen::MatrixXd* SklearnPeer::deformations_ = nullptr;
MarkLayout* SklearnPeer::marks_ = nullptr;

TEST_F(SklearnPeer, GridMarksK2) { compare(2); }
TEST_F(SklearnPeer, GridMarksK6) { compare(6); }

}  // namespace
}  // namespace avhmm
