// `avhmm invert --blendshapes / --visemes` on a GRID utterance with the shipped model: the
// documented header (t_s + the 52 ARKit names / the 15 visemes), one row per frame of -o,
// weights in [0, 1], visemes summing to 1, and jawOpen following the .fap stream's open_jaw
// (jawOpen = open_jaw / 300, the integer FAP within half a unit).
#include <gtest/gtest.h>

#include <filesystem>

#include "avhmm/fap/blendshapes.h"
#include "avhmm/fap/fap_stream.h"
#include "avhmm/fap/visemes.h"
#include "avhmm/io/csv_table.h"
#include "cli_runner.h"
#include "test_support.h"

namespace avhmm {
namespace {

TEST(BlendshapesCli, InvertWritesArkitAndVisemeColumns) {
  AVHMM_REQUIRE_SHARED("data/grid_s1/audio/bbaf2n.wav");
  const std::string work = test::make_temp_dir("avhmm-blendshapes");
  const std::string wav = test::shared_dir() + "/data/grid_s1/audio/bbaf2n.wav";
  const std::string model = std::string(AVHMM_SOURCE_DIR) + "/models/default.json";
  const auto run = test::run_cli("invert '" + model + "' '" + wav + "' -o " + work + "/v.csv --fap " + work +
                                 "/a.fap --blendshapes " + work + "/bs.csv --visemes " + work + "/vis.csv");
  ASSERT_EQ(run.exit_code, 0) << run.output;

  // The header, spelled out as docs/cli.md gives it.
  const std::string bs_text = test::read_file_bytes(work + "/bs.csv");
  EXPECT_EQ(bs_text.substr(0, bs_text.find('\n')),
            "t_s,eyeBlinkLeft,eyeLookDownLeft,eyeLookInLeft,eyeLookOutLeft,eyeLookUpLeft,eyeSquintLeft,eyeWideLeft,"
            "eyeBlinkRight,eyeLookDownRight,eyeLookInRight,eyeLookOutRight,eyeLookUpRight,eyeSquintRight,eyeWideRight,"
            "jawForward,jawRight,jawLeft,jawOpen,mouthClose,mouthFunnel,mouthPucker,mouthRight,mouthLeft,"
            "mouthSmileLeft,mouthSmileRight,mouthFrownLeft,mouthFrownRight,mouthDimpleLeft,mouthDimpleRight,"
            "mouthStretchLeft,mouthStretchRight,mouthRollLower,mouthRollUpper,mouthShrugLower,mouthShrugUpper,"
            "mouthPressLeft,mouthPressRight,mouthLowerDownLeft,mouthLowerDownRight,mouthUpperUpLeft,mouthUpperUpRight,"
            "browDownLeft,browDownRight,browInnerUp,browOuterUpLeft,browOuterUpRight,cheekPuff,cheekSquintLeft,"
            "cheekSquintRight,noseSneerLeft,noseSneerRight,tongueOut");
  const std::string vis_text = test::read_file_bytes(work + "/vis.csv");
  EXPECT_EQ(vis_text.substr(0, vis_text.find('\n')), "t_s,sil,PP,FF,TH,DD,kk,CH,SS,nn,RR,aa,E,ih,oh,ou");

  const io::CsvTable visual = *io::read_csv(work + "/v.csv");
  const auto bs = io::read_csv(work + "/bs.csv");
  const auto vis = io::read_csv(work + "/vis.csv");
  ASSERT_TRUE(bs.ok()) << bs.message();
  ASSERT_TRUE(vis.ok()) << vis.message();
  ASSERT_EQ(bs->values.rows(), visual.values.rows());
  ASSERT_EQ(vis->values.rows(), visual.values.rows());
  ASSERT_EQ(bs->values.cols(), 1 + kNumArkitBlendshapes);
  EXPECT_TRUE(bs->values.col(0).isApprox(visual.values.col(0)));  // the same t_s

  const Eigen::MatrixXd weights = bs->values.rightCols(kNumArkitBlendshapes);
  EXPECT_GE(weights.minCoeff(), 0.0);
  EXPECT_LE(weights.maxCoeff(), 1.0);
  for (Eigen::Index t = 0; t < vis->values.rows(); ++t) {
    EXPECT_NEAR(vis->values.row(t).tail(kNumVisemes).sum(), 1.0, 1e-7) << t;  // 9 printed digits × 15
    EXPECT_GE(vis->values.row(t).tail(kNumVisemes).minCoeff(), 0.0);
  }

  // jawOpen moves in speech ("bin blue at f two now") …
  const Eigen::VectorXd jaw = weights.col(static_cast<int>(ArkitBlendshape::kJawOpen));
  EXPECT_LT(jaw.minCoeff(), 0.05);
  EXPECT_GT(jaw.maxCoeff(), 0.4);
  // … as open_jaw of the .fap stream (rounded to integers, negatives clamped to 0) says.
  const auto stream = parse_fap_text(test::read_file_bytes(work + "/a.fap"), "a.fap");
  ASSERT_TRUE(stream.ok()) << stream.message();
  ASSERT_EQ(static_cast<Eigen::Index>(stream->frames.size()), jaw.size());
  for (Eigen::Index t = 0; t < jaw.size(); ++t) {
    const double open_jaw = stream->frames[t].value[3 - 1];
    EXPECT_NEAR(jaw(t), std::min(open_jaw / 300, 1.0), 0.5 / 300 + 1e-9) << "frame " << t;
  }
  std::filesystem::remove_all(work);
}

}  // namespace
}  // namespace avhmm
