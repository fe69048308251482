// FAP table, FAPU closed forms, marks ↔ FAPs round trip and the .fap text format.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "avhmm/fap/fap_compute.h"
#include "avhmm/fap/fap_mapping.h"
#include "avhmm/fap/fap_stream.h"
#include "fap/fap_text_support.h"

namespace avhmm {
namespace {

using test::fap_mask;

// The GRID mouth subset's marks, in image pixels (y down), with a nose-tip mark that is
// not 9.15 and so not mapped. Values near bbaf2n's first frame.
const std::vector<std::string> kGridNames = {"lcorner_R", "lcorner_L", "ulip_outer", "llip_outer", "ulip_inner",
                                             "llip_inner", "chin", "nose_tip", "nose_bridge"};
Eigen::VectorXd grid_neutral() {
  Eigen::VectorXd f(18);
  f << 140.7, 177.2, 159.3, 159.8, 159.4, 159.8, 160.3, 158.6, 156.1,  // x
      218.0, 216.1, 212.0, 226.7, 216.1, 219.8, 243.7, 190.6, 160.9;   // y
  return f;
}

FapMapping grid_mapping() {
  Result<FapMapping> mapping = make_fap_mapping(kGridNames, 2, AxisMap::image(), known_feature_points(kGridNames), grid_neutral());
  EXPECT_TRUE(mapping.ok()) << mapping.message();
  return *mapping;
}

TEST(FapTable, DirectionsFollowTheStandard) {
  EXPECT_EQ(supported_faps().size(), 26u);
  EXPECT_EQ(std::string(find_fap(3)->name), "open_jaw");
  EXPECT_FALSE(find_fap(3)->bidirectional);
  EXPECT_EQ(fap_direction(*find_fap(3)), (std::array<double, 3>{0, -1, 0}));   // down
  EXPECT_EQ(fap_direction(*find_fap(5)), (std::array<double, 3>{0, 1, 0}));    // up
  EXPECT_EQ(fap_direction(*find_fap(53)), (std::array<double, 3>{1, 0, 0}));   // the face's left
  EXPECT_EQ(fap_direction(*find_fap(54)), (std::array<double, 3>{-1, 0, 0}));  // the face's right
  EXPECT_EQ(fap_direction(*find_fap(14)), (std::array<double, 3>{0, 0, 1}));   // forward
  EXPECT_EQ(find_fap(19), nullptr);
  EXPECT_EQ(find_fap(61), nullptr);
}

TEST(Fapu, ClosedFormsOfAnnexC) {
  // Feature points in the MPEG-4 frame (+y up, +x the face's left).
  const std::vector<std::string> names = {"3.1", "3.3", "3.5", "3.6", "9.15", "2.2", "8.3", "8.4"};
  Eigen::MatrixXd p(8, 3);
  p << 30, 52, 0,   30, 40, 0,   31, 46, 0,   -29, 46, 0,   0, 0, 0,   0, -21, 0,   26, -24, 0,   -25, -24, 0;
  Result<Fapu> fapu = measure_fapu(names, p);
  ASSERT_TRUE(fapu.ok()) << fapu.message();
  EXPECT_DOUBLE_EQ(fapu->irisd0, 12);
  EXPECT_DOUBLE_EQ(fapu->es0, 60);
  EXPECT_DOUBLE_EQ(fapu->ens0, 46);
  EXPECT_DOUBLE_EQ(fapu->mns0, 21);
  EXPECT_DOUBLE_EQ(fapu->mw0, 51);
  EXPECT_DOUBLE_EQ(fapu->unit(FapUnit::kMw), 51.0 / 1024);
  EXPECT_DOUBLE_EQ(fapu->unit(FapUnit::kAu), 1e-5);
  EXPECT_EQ(fapu->mns0_source, FapuSource::kMeasured);
}

TEST(Fapu, FallbacksAreFlagged) {
  // No nose base: MNS0 = 0.40 · MW0.
  Eigen::MatrixXd p(3, 3);
  p << 26, -24, 0,   -25, -24, 0,   0, -21, 0;
  Result<Fapu> fapu = measure_fapu({"8.3", "8.4", "2.2"}, p);
  ASSERT_TRUE(fapu.ok());
  EXPECT_DOUBLE_EQ(fapu->mns0, 0.40 * 51);
  EXPECT_EQ(fapu->mns0_source, FapuSource::kMouthWidthRatio);
  EXPECT_TRUE(std::isnan(fapu->es0));
  // One corner (EMA): mirrored about the midline point 8.1.
  Eigen::MatrixXd q(2, 3);
  q << 24, -24, 0,   1, -18, 0;
  fapu = measure_fapu({"8.3", "8.1"}, q);
  ASSERT_TRUE(fapu.ok());
  EXPECT_DOUBLE_EQ(fapu->mw0, 46);
  EXPECT_EQ(fapu->mw0_source, FapuSource::kMirroredCorner);
  // Fallback off, or swapped corners: errors that say why.
  FapuOptions strict;
  strict.mns0_per_mw0 = 0;
  fapu = measure_fapu({"8.3", "8.4", "2.2"}, p, strict);
  ASSERT_FALSE(fapu.ok());
  EXPECT_NE(fapu.message().find("9.15"), std::string::npos);
  Eigen::MatrixXd swapped = p;
  swapped.row(0).swap(swapped.row(1));
  fapu = measure_fapu({"8.3", "8.4", "2.2"}, swapped);
  ASSERT_FALSE(fapu.ok());
  EXPECT_NE(fapu.message().find("MW0"), std::string::npos);
  fapu = measure_fapu({"2.2"}, p.row(2));
  ASSERT_FALSE(fapu.ok());
  EXPECT_NE(fapu.message().find("8.3 and 8.4"), std::string::npos);
}

TEST(FapMapping, GridMouthSubset) {
  const FapMapping mapping = grid_mapping();
  // 7 of the 9 marks are feature points; the nose marks are not (the tip is not 9.15).
  EXPECT_EQ(mapping.points.size(), 7u);
  EXPECT_EQ(mapping.find_point("9.15"), -1);
  EXPECT_EQ(mapping.fapu.mns0_source, FapuSource::kMouthWidthRatio);
  EXPECT_NEAR(mapping.fapu.mw0, 177.2 - 140.7, 1e-12);  // lcorner_L is 8.3, on the image's right
  // FAPs of 2.1 (open_jaw, shift_jaw), 2.2, 2.3, 8.1–8.4; nothing in z.
  EXPECT_EQ(mapping.faps, (std::vector<int>{3, 4, 5, 15, 51, 52, 53, 54, 59, 60}));
  EXPECT_TRUE(validate_fap_mapping(mapping).ok());
}

TEST(FapMapping, BadMappingsAreNamed) {
  auto make = [](std::vector<std::pair<std::string, std::string>> fps) {
    return make_fap_mapping(kGridNames, 2, AxisMap::image(), fps, grid_neutral());
  };
  EXPECT_NE(make({{"8.3", "no_such_mark"}}).message().find("no_such_mark"), std::string::npos);
  EXPECT_NE(make({{"8.3", "lcorner_L"}, {"8.3", "lcorner_R"}}).message().find("twice"), std::string::npos);
  EXPECT_NE(make({{"99.1", "chin"}}).message().find("99.1"), std::string::npos);
  Eigen::VectorXd short_face = Eigen::VectorXd::Zero(5);
  EXPECT_FALSE(make_fap_mapping(kGridNames, 2, AxisMap::image(), {{"8.3", "chin"}}, short_face).ok());
}

TEST(ComputeFaps, SignsInImageCoordinates) {
  const FapMapping mapping = grid_mapping();
  const double mns = mapping.fapu.mns0 / 1024, mw = mapping.fapu.mw0 / 1024;
  Eigen::VectorXd f = grid_neutral();
  const int P = 9;
  f(P + 6) += 10;   // chin 10 px down in the image
  f(P + 3) += 10;   // outer lower lip goes with it
  f(P + 5) += 12;   // inner lower lip 2 px further than the jaw
  f(1) += 2;        // lcorner_L (the face's left, image right) 2 px outward
  f(0) -= 3;        // lcorner_R 3 px outward (image left)
  f(P + 4) -= 1;    // inner upper lip 1 px up
  Result<FapValues> faps = compute_faps(mapping, f);
  ASSERT_TRUE(faps.ok()) << faps.message();
  EXPECT_NEAR(faps->get(3), 10 / mns, 1e-9);    // open_jaw > 0: jaw down
  EXPECT_NEAR(faps->get(52), 0, 1e-9);          // lower lip moved only with the jaw
  EXPECT_NEAR(faps->get(5), -2 / mns, 1e-9);    // raise_b_midlip < 0: lower inner lip lower than the jaw carries it
  EXPECT_NEAR(faps->get(53), 2 / mw, 1e-9);
  EXPECT_NEAR(faps->get(54), 3 / mw, 1e-9);
  EXPECT_NEAR(faps->get(4), -1 / mns, 1e-9);    // lower_t_midlip < 0: raised
  EXPECT_NEAR(faps->get(15), 0, 1e-9);
  EXPECT_FALSE(faps->has(14));
  EXPECT_FALSE(compute_faps(mapping, Eigen::VectorXd::Zero(17)).ok());
}

TEST(ComputeFaps, ReappliedToTheNeutralReproducesTheMarks) {
  const FapMapping mapping = grid_mapping();
  const Eigen::VectorXd neutral = grid_neutral();
  // Coordinates the FAPs cover, from the table by hand: 2.1 x,y; 2.2, 2.3, 8.1, 8.2 y; 8.3, 8.4 x,y.
  const int P = 9;
  const std::vector<int> covered = {0, 1, 6, P + 0, P + 1, P + 2, P + 3, P + 4, P + 5, P + 6};
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 3);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd f = neutral;
    for (int i = 0; i < f.size(); ++i) f(i) += noise(rng);
    Result<FapValues> faps = compute_faps(mapping, f);
    ASSERT_TRUE(faps.ok());
    const Eigen::VectorXd back = apply_faps(mapping, *faps, neutral);
    for (int i = 0; i < f.size(); ++i) {
      const bool is_covered = std::find(covered.begin(), covered.end(), i) != covered.end();
      EXPECT_NEAR(back(i), is_covered ? f(i) : neutral(i), 1e-9) << "coordinate " << i;
    }
  }
}

TEST(ComputeFaps, ThreeDimensionalEmaAxes) {
  // Haskins EMA axes: x anterior, y lateral (left +), z up; sensors UL, LL, ML (one corner), JAW.
  const std::vector<std::string> names = {"UL", "LL", "ML", "JAW"};
  Eigen::VectorXd f(12);
  f << 10, 9, 2, 3,   0, 0, 24, 0,   -5, -20, -12, -40;
  Result<FapMapping> mapping = make_fap_mapping(names, 3, AxisMap::haskins_ema(),
                                                {{"8.1", "UL"}, {"8.2", "LL"}, {"8.3", "ML"}, {"2.1", "JAW"}}, f);
  ASSERT_TRUE(mapping.ok()) << mapping.message();
  EXPECT_DOUBLE_EQ(mapping->fapu.mw0, 48);
  EXPECT_EQ(mapping->fapu.mw0_source, FapuSource::kMirroredCorner);
  EXPECT_NE(std::find(mapping->faps.begin(), mapping->faps.end(), 14), mapping->faps.end());  // thrust_jaw: z
  Eigen::VectorXd g = f;
  g(3) += 2;  // jaw 2 mm anterior
  Result<FapValues> faps = compute_faps(*mapping, g);
  ASSERT_TRUE(faps.ok());
  EXPECT_NEAR(faps->get(14), 2 / mapping->fapu.unit(FapUnit::kMns), 1e-9);
}

FapStream sample_stream() {
  FapStream stream;
  stream.name = "test";
  stream.frame_rate_hz = 29.97;
  for (int t = 0; t < 3; ++t) {
    FapFrame frame;
    frame.number = t * 2;
    frame.present[3 - 1] = true;
    frame.value[3 - 1] = 100 * t;
    frame.present[53 - 1] = true;
    frame.value[53 - 1] = -50 + t;
    if (t == 1) {
      frame.present[0] = true;
      frame.viseme = {3, 7, 20, 1};
      frame.present[48 - 1] = true;  // head pitch: not supported, passes through
      frame.value[48 - 1] = 12345;
    }
    stream.frames.push_back(frame);
  }
  return stream;
}

TEST(FapStream, WriteReadRoundTrip) {
  const FapStream stream = sample_stream();
  Result<std::string> text = format_fap_text(stream);
  ASSERT_TRUE(text.ok()) << text.message();
  EXPECT_EQ(text->substr(0, text->find('\n')), "2.1 test 29.97 3");
  Result<FapStream> back = parse_fap_text("# a comment\n\n" + *text, "t.fap");
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_EQ(back->name, "test");
  EXPECT_DOUBLE_EQ(back->frame_rate_hz, 29.97);
  ASSERT_EQ(back->frames.size(), 3u);
  for (int t = 0; t < 3; ++t) {
    EXPECT_EQ(back->frames[t].number, stream.frames[t].number);
    EXPECT_EQ(back->frames[t].present, stream.frames[t].present);
    EXPECT_EQ(back->frames[t].value, stream.frames[t].value);
    EXPECT_EQ(back->frames[t].viseme, stream.frames[t].viseme);
  }
  EXPECT_EQ(*format_fap_text(*back), *text);
}


TEST(FapStream, BadInputsNameTheProblem) {
  auto error = [](const std::string& text) {
    Result<FapStream> r = parse_fap_text(text, "bad.fap");
    EXPECT_FALSE(r.ok());
    return r.message();
  };
  EXPECT_NE(error("").find("empty"), std::string::npos);
  EXPECT_NE(error("2.0 x 25 1\n").find("header"), std::string::npos);
  EXPECT_NE(error("2.1 x -25 0\n").find("frame rate"), std::string::npos);
  EXPECT_NE(error("2.1 x 25 1\n" + fap_mask({3}, 67) + "0 100\n").find("67 flags, expected 68"), std::string::npos);
  EXPECT_NE(error("2.1 x 25 1\n" + fap_mask({3}) + "0 100 5\n").find("value line has 3 numbers"), std::string::npos);
  // Values out of range or fractional are warnings, not errors (fap_stream_lenient_test.cc).
  EXPECT_TRUE(parse_fap_text("2.1 x 25 1\n" + fap_mask({3}) + "0 2000\n", "bad.fap").ok());
  EXPECT_NE(error("2.1 x 25 1\n" + fap_mask({3}) + "0 1,5\n").find("not a number"), std::string::npos);
  EXPECT_NE(error("2.1 x 25 2\n" + fap_mask({3}) + "0 10\n").find("announces 2 frames, the file has 1"), std::string::npos);
  EXPECT_NE(error("2.1 x 25 2\n" + fap_mask({3}) + "4 10\n" + fap_mask({3}) + "4 10\n").find("does not follow"), std::string::npos);
  EXPECT_NE(error("2.1 x 25 1\n" + fap_mask({3})).find("without a value line"), std::string::npos);
  std::string bad_flag = fap_mask({3});
  bad_flag[0] = '2';
  EXPECT_NE(error("2.1 x 25 1\n" + bad_flag + "0 1\n").find("expected 0 or 1"), std::string::npos);
  // The error names the line.
  EXPECT_NE(error("2.1 x 25 1\n" + fap_mask({3}) + "0 inf\n").find("bad.fap:3:"), std::string::npos);
  FapStream stream = sample_stream();
  stream.frames[0].value[3 - 1] = 5000;
  EXPECT_FALSE(format_fap_text(stream).ok());
}

TEST(MarksToFapStream, AClampedJawKeepsTheLowerLipWhereTheMarksPutIt) {
  const FapMapping mapping = grid_mapping();
  const double mns = mapping.fapu.mns0 / 1024;
  Eigen::MatrixXd faces(1, 18);
  faces.row(0) = grid_neutral().transpose();
  faces(0, 9 + 6) -= 3;  // chin 3 px up (open_jaw −3/MNS → clamped to 0)
  faces(0, 9 + 3) -= 3;  // outer lower lip up with it
  Result<FapStream> stream = marks_to_fap_stream(mapping, faces, 25, "grid");
  ASSERT_TRUE(stream.ok());
  EXPECT_EQ(stream->frames[0].value[3 - 1], 0);
  EXPECT_EQ(stream->frames[0].value[52 - 1], static_cast<int>(std::round(3 / mns)));  // raised 3 px from the closed jaw
  EXPECT_EQ(stream->frames[0].value[5 - 1], 0);  // the inner lower lip did not move: 0 from the closed jaw
}

TEST(MarksToFapStream, QuantisesClampsAndKeepsMissingFrames) {
  const FapMapping mapping = grid_mapping();
  Eigen::MatrixXd faces(3, 18);
  faces.row(0) = grid_neutral().transpose();
  faces.row(1) = grid_neutral().transpose();
  faces(1, 9 + 6) -= 2;  // chin 2 px up: open_jaw < 0 → clamped to 0
  faces.row(2).setConstant(std::nan(""));
  FapQuantizeReport report;
  Result<FapStream> stream = marks_to_fap_stream(mapping, faces, 25, "grid", {}, &report);
  ASSERT_TRUE(stream.ok()) << stream.message();
  EXPECT_EQ(report.frames, 3);
  EXPECT_EQ(report.missing_frames, 1);
  EXPECT_EQ(report.clamped_values, 1);
  EXPECT_TRUE(stream->frames[1].present[3 - 1]);
  EXPECT_EQ(stream->frames[1].value[3 - 1], 0);
  // The lower lip stayed: relative to the jaw as written (closed, 0) it is still at 0,
  // although relative to the raised chin it read −2 px.
  EXPECT_EQ(stream->frames[1].value[52 - 1], 0);
  EXPECT_EQ(stream->frames[1].value[5 - 1], 0);
  for (bool p : stream->frames[2].present) EXPECT_FALSE(p);
  FapQuantizeOptions strict;
  strict.clamp_unidirectional = false;
  Result<FapStream> refused = marks_to_fap_stream(mapping, faces, 25, "grid", strict);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("unidirectional"), std::string::npos);
  Result<std::string> text = marks_to_fap_text(mapping, faces, 25, "grid");
  ASSERT_TRUE(text.ok());
  EXPECT_TRUE(parse_fap_text(*text, "x").ok());
}

}  // namespace
}  // namespace avhmm

namespace avhmm {
namespace {

TEST(FapMapping, FeaturePointsWithoutFapsAreKeptButDefineNothing) {
  // The nose tip (9.3) is a valid FDP point; it defines no jaw/lip FAP.
  Result<FapMapping> mapping = make_fap_mapping(kGridNames, 2, AxisMap::image(),
                                                {{"8.3", "lcorner_L"}, {"8.4", "lcorner_R"}, {"9.3", "nose_tip"}}, grid_neutral());
  ASSERT_TRUE(mapping.ok()) << mapping.message();
  EXPECT_EQ(mapping->faps, (std::vector<int>{53, 54, 59, 60}));
  for (const char* bad : {"1.1", "12.1", "8.0", "8.17", "8.", ".3", "8.03", "x.y", "83"}) {
    EXPECT_FALSE(make_fap_mapping(kGridNames, 2, AxisMap::image(), {{bad, "chin"}, {"8.3", "lcorner_L"}, {"8.4", "lcorner_R"}},
                                  grid_neutral()).ok()) << bad;
  }
}

}  // namespace
}  // namespace avhmm
