// The model file: save → load is bit-exact (full and diagonal), and the loader rejects each
// kind of damage with its own message naming the field.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "avhmm/model/model.h"
#include "random_model.h"

namespace avhmm {
namespace {

using Json = nlohmann::json;

bool bit_equal(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
}

void expect_bit_equal(const Model& a, const Model& b) {
  EXPECT_EQ(a.context, b.context);
  EXPECT_EQ(a.inversion.lag_frames, b.inversion.lag_frames);
  EXPECT_EQ(a.inversion.history_frames, b.inversion.history_frames);
  EXPECT_EQ(a.inversion.iterations, b.inversion.iterations);
  EXPECT_EQ(a.inversion.smoothing_sigma_frames, b.inversion.smoothing_sigma_frames);
  const MfccOptions &ma = a.mfcc, &mb = b.mfcc;
  EXPECT_EQ(std::memcmp(&ma.sample_rate_hz, &mb.sample_rate_hz, 8), 0);
  EXPECT_EQ(ma.num_ceps, mb.num_ceps);
  EXPECT_EQ(ma.window_type, mb.window_type);
  EXPECT_EQ(ma.dither_seed, mb.dither_seed);
  EXPECT_EQ(std::memcmp(&ma.dither, &mb.dither, 8), 0);
  EXPECT_EQ(std::memcmp(&ma.preemphasis, &mb.preemphasis, 8), 0);
  ASSERT_EQ(a.normalization.has_value(), b.normalization.has_value());
  if (a.normalization) {
    EXPECT_TRUE(bit_equal(a.normalization->mean, b.normalization->mean));
    EXPECT_TRUE(bit_equal(a.normalization->stddev, b.normalization->stddev));
  }
  EXPECT_EQ(a.basis.marks.names, b.basis.marks.names);
  EXPECT_EQ(a.basis.marks.dim, b.basis.marks.dim);
  EXPECT_TRUE(bit_equal(a.basis.neutral, b.basis.neutral));
  EXPECT_TRUE(bit_equal(a.basis.components, b.basis.components));
  EXPECT_EQ(a.basis.head.motion, b.basis.head.motion);
  EXPECT_EQ(a.basis.head.marks, b.basis.head.marks);
  EXPECT_TRUE(bit_equal(a.basis.head.positions, b.basis.head.positions));
  EXPECT_EQ(a.av.audio_dim, b.av.audio_dim);
  EXPECT_EQ(a.av.visual_deltas, b.av.visual_deltas);
  EXPECT_EQ(a.av.hmm.covariance_type, b.av.hmm.covariance_type);
  EXPECT_TRUE(bit_equal(a.av.hmm.initial, b.av.hmm.initial));
  EXPECT_TRUE(bit_equal(a.av.hmm.transition, b.av.hmm.transition));
  EXPECT_TRUE(bit_equal(a.av.hmm.weights, b.av.hmm.weights));
  EXPECT_TRUE(bit_equal(a.av.hmm.means, b.av.hmm.means));
  ASSERT_EQ(a.av.hmm.covariances.size(), b.av.hmm.covariances.size());
  for (std::size_t k = 0; k < a.av.hmm.covariances.size(); ++k)
    EXPECT_TRUE(bit_equal(a.av.hmm.covariances[k], b.av.hmm.covariances[k])) << "covariance " << k;
  EXPECT_EQ(a.provenance.corpus, b.provenance.corpus);
  EXPECT_EQ(a.provenance.seed, b.provenance.seed);
  EXPECT_EQ(a.provenance.iterations, b.provenance.iterations);
  EXPECT_EQ(std::memcmp(&a.provenance.final_log_likelihood, &b.provenance.final_log_likelihood, 8), 0);
  EXPECT_EQ(a.provenance.tool_version, b.provenance.tool_version);
  EXPECT_EQ(a.provenance.date, b.provenance.date);
  EXPECT_EQ(a.provenance.notice, b.provenance.notice);
  if (a.normalization && b.normalization) {
    EXPECT_EQ(std::memcmp(&a.normalization->adapt_prior_frames, &b.normalization->adapt_prior_frames, 8), 0);
    EXPECT_EQ(std::memcmp(&a.normalization->adapt_time_constant_frames, &b.normalization->adapt_time_constant_frames, 8), 0);
    EXPECT_EQ(a.normalization->adapt_variance, b.normalization->adapt_variance);
  }
  ASSERT_EQ(a.projection.has_value(), b.projection.has_value());
  if (a.projection) {
    EXPECT_TRUE(bit_equal(a.projection->mean, b.projection->mean));
    EXPECT_TRUE(bit_equal(a.projection->matrix, b.projection->matrix));
  }
}

// Save, load: bit-equal; save the loaded model again: the same bytes.
void expect_round_trip(const Model& model) {
  const Result<SerializedModel> file = serialize_model(model);
  ASSERT_TRUE(file.ok()) << file.message();
  const Result<Model> loaded = load_model(file->json, file->blob);
  ASSERT_TRUE(loaded.ok()) << loaded.message();
  expect_bit_equal(model, *loaded);
  const Result<SerializedModel> again = serialize_model(*loaded);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->json, file->json);
  EXPECT_EQ(again->blob, file->blob);
}

class RoundTrip : public ::testing::TestWithParam<CovarianceType> {};

TEST_P(RoundTrip, SaveLoadIsBitExact) {
  Model model = test::random_model(GetParam(), 4, 3, 2, 1, 2, 42);
  // Values whose shortest decimal form is long, and extremes, survive too.
  model.av.hmm.means(0, 0) = 0.1 + 0.2;
  model.av.hmm.means(1, 1) = std::numeric_limits<double>::denorm_min();
  model.av.hmm.means(2, 2) = -std::numeric_limits<double>::max();
  model.provenance.seed = std::numeric_limits<std::uint64_t>::max();
  expect_round_trip(model);
}

TEST_P(RoundTrip, WithFapMapping) {
  Model model = test::random_model(GetParam(), 2, 2, 3, 1, 2, 6);
  test::add_fap_mapping(model, 6);
  const Result<SerializedModel> file = serialize_model(model);
  ASSERT_TRUE(file.ok()) << file.message();
  const Result<Model> loaded = load_model(file->json, file->blob);
  ASSERT_TRUE(loaded.ok()) << loaded.message();
  expect_bit_equal(model, *loaded);
  ASSERT_TRUE(loaded->fap.has_value());
  EXPECT_EQ(loaded->fap->faps, model.fap->faps);
  EXPECT_EQ(std::memcmp(&loaded->fap->fapu.mw0, &model.fap->fapu.mw0, 8), 0);
  const Result<SerializedModel> again = serialize_model(*loaded);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->json, file->json);
  EXPECT_EQ(again->blob, file->blob);
}

// A model of the real-voice front end: adaptive normalisation, a PCA of the stacked frames
// (the HMM sees Dp = 9 of the 15 stacked dimensions) and a provenance notice.
TEST_P(RoundTrip, WithAdaptiveNormalisationProjectionAndNotice) {
  Model model = test::random_model(GetParam(), 2, 2, 3, 1, 2, 8);  // HMM audio_dim 3·3 = 9
  model.context = ContextWindow::symmetric(2);                     // stacked: 3·5 = 15
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  FeatureProjection p;
  p.mean = Eigen::VectorXd::NullaryExpr(15, [&] { return g(rng); });
  p.matrix = Eigen::MatrixXd::NullaryExpr(9, 15, [&] { return g(rng); });
  model.projection = p;
  model.normalization->adapt_prior_frames = 12.5;
  model.normalization->adapt_time_constant_frames = 50;
  model.normalization->adapt_variance = true;
  model.provenance.notice = "Trained on test data (CC BY 4.0)";
  expect_round_trip(model);
  // A projection whose rows do not match the HMM is refused on save, naming both.
  Model wrong = model;
  wrong.projection->matrix = Eigen::MatrixXd::Ones(8, 15);
  EXPECT_NE(serialize_model(wrong).message().find("frontend.projection's rows"), std::string::npos);
  wrong = model;
  wrong.normalization->adapt_time_constant_frames = 0.5;
  EXPECT_NE(serialize_model(wrong).message().find("adapt_time_constant_frames"), std::string::npos);
}

// A context of P past and F future frames is written as {"past", "future"}; a symmetric one
// stays the number tc, so files written before P:F existed read and write as they were.
TEST_P(RoundTrip, AsymmetricContext) {
  Model model = test::random_model(GetParam(), 2, 2, 3, 1, 2, 10);  // 3 stacked frames
  const Json symmetric = Json::parse(serialize_model(model)->json);
  EXPECT_EQ(symmetric["frontend"]["context"], 1);
  model.context = {2, 0};  // still 3 frames: t-2, t-1, t
  expect_round_trip(model);
  const Json doc = Json::parse(serialize_model(model)->json);
  EXPECT_EQ(doc["frontend"]["context"], Json({{"past", 2}, {"future", 0}}));
  const std::string blob = serialize_model(model)->blob;
  const Result<Model> loaded = load_model(doc.dump(), blob);
  ASSERT_TRUE(loaded.ok()) << loaded.message();
  EXPECT_EQ(loaded->context, (ContextWindow{2, 0}));
  // Damage names the field.
  Json bad = doc;
  bad["frontend"]["context"]["future"] = -1;
  EXPECT_NE(load_model(bad.dump(), blob).message().find("frontend.context.future"), std::string::npos);
  bad = doc;
  bad["frontend"]["context"].erase("past");
  EXPECT_NE(load_model(bad.dump(), blob).message().find("frontend.context.past"), std::string::npos);
  bad = doc;
  bad["frontend"]["context"]["past"] = 3;  // 4 frames: audio_dim no longer agrees
  EXPECT_NE(load_model(bad.dump(), blob).message().find("past + future + 1"), std::string::npos);
}

// The optional "inversion" section: written only when the model asks for a lag.
TEST_P(RoundTrip, StreamingLag) {
  Model model = test::random_model(GetParam(), 2, 2, 3, 1, 2, 11);
  EXPECT_FALSE(Json::parse(serialize_model(model)->json).contains("inversion"));
  model.inversion.lag_frames = 0;
  expect_round_trip(model);
  Model full = model;
  full.inversion.history_frames = 0;
  full.inversion.iterations = 1;
  expect_round_trip(full);
  const Json full_doc = Json::parse(serialize_model(full)->json);
  EXPECT_EQ(full_doc["inversion"], Json({{"lag_frames", 0}, {"history_frames", 0}, {"iterations", 1}}));
  Json bad_iterations = full_doc;
  bad_iterations["inversion"]["iterations"] = 0;
  EXPECT_NE(load_model(bad_iterations.dump(), serialize_model(full)->blob).message().find("inversion.iterations"),
            std::string::npos);
  const Result<SerializedModel> file = serialize_model(model);
  Json doc = Json::parse(file->json);
  EXPECT_EQ(doc["inversion"], Json({{"lag_frames", 0}}));
  EXPECT_EQ(load_model(doc.dump(), file->blob)->inversion.lag_frames, 0);
  doc["inversion"]["lag_frames"] = 101;
  EXPECT_NE(load_model(doc.dump(), file->blob).message().find("inversion.lag_frames"), std::string::npos);
  doc["inversion"]["lag_frames"] = 1.5;
  EXPECT_NE(load_model(doc.dump(), file->blob).message().find("inversion.lag_frames"), std::string::npos);
  // Smoothing goes in the same section, and is checked.
  Model smoothed = model;
  smoothed.inversion.smoothing_sigma_frames = 1.0;
  expect_round_trip(smoothed);
  Json with_smoothing = Json::parse(serialize_model(smoothed)->json);
  EXPECT_EQ(with_smoothing["inversion"]["smoothing_sigma_frames"], 1.0);
  with_smoothing["inversion"]["smoothing_sigma_frames"] = -2;
  EXPECT_NE(load_model(with_smoothing.dump(), file->blob).message().find("inversion.smoothing_sigma_frames"),
            std::string::npos);
  doc["inversion"] = 3;
  EXPECT_NE(load_model(doc.dump(), file->blob).message().find("inversion"), std::string::npos);
}

TEST_P(RoundTrip, WithoutNormalization) {
  Model model = test::random_model(GetParam(), 2, 2, 3, 1, 2, 5);
  model.normalization.reset();
  const Result<SerializedModel> file = serialize_model(model);
  ASSERT_TRUE(file.ok()) << file.message();
  const Result<Model> loaded = load_model(file->json, file->blob);
  ASSERT_TRUE(loaded.ok()) << loaded.message();
  EXPECT_FALSE(loaded->normalization.has_value());
  expect_bit_equal(model, *loaded);
}

TEST_P(RoundTrip, BlobSizeIsExactlyTheArrays) {
  const int n = 3, m = 2, c = 4, k = 2, d = c + k, face = 2 * (k + 1);
  const Result<SerializedModel> file = serialize_model(test::random_model(GetParam(), n, m, c, 0, k, 1));
  ASSERT_TRUE(file.ok());
  const int cov = GetParam() == CovarianceType::kFull ? n * m * d * d : n * m * d;
  const int hmm = n + n * n + n * m + n * m * d + cov;
  const int frontend = 2 * c;                   // normalisation mean, stddev
  const int visual = face + face * k + 2 * 2;   // f_0, U, two head reference points
  EXPECT_EQ(file->blob.size(), 8u * (hmm + frontend + visual));
}

// The model with its HMM's visual block doubled to [o_v; Δo_v] (K = the basis's).
Model with_visual_deltas(Model model) {
  GmmHmm& hmm = model.av.hmm;
  const int d = hmm.dim(), k = model.basis.num_components();
  Eigen::MatrixXd means(hmm.means.rows(), d + k);
  means << hmm.means, 0.5 * hmm.means.rightCols(k);
  hmm.means = means;
  for (Eigen::MatrixXd& c : hmm.covariances) {
    Eigen::MatrixXd grown = Eigen::MatrixXd::Zero(d + k, d + k);
    grown.topLeftCorner(d, d) = c;
    grown.bottomRightCorner(k, k) = 0.25 * Eigen::MatrixXd::Identity(k, k);
    c = grown;
  }
  model.av.visual_deltas = 1;
  return model;
}

TEST_P(RoundTrip, VisualDeltasAreVersionTwoAndModelsWithoutStayVersionOne) {
  const Model plain = test::random_model(GetParam(), 3, 2, 3, 1, 2, 13);
  const Model model = with_visual_deltas(plain);
  expect_round_trip(model);
  const Result<SerializedModel> file = serialize_model(model);
  ASSERT_TRUE(file.ok()) << file.message();
  const Json doc = Json::parse(file->json);
  EXPECT_EQ(doc["format"]["version"], 2);
  EXPECT_EQ(doc["hmm"]["visual_deltas"], 1);
  EXPECT_EQ(doc["hmm"]["visual_dim"], 4);
  const Result<SerializedModel> old = serialize_model(plain);
  ASSERT_TRUE(old.ok());
  const Json old_doc = Json::parse(old->json);
  EXPECT_EQ(old_doc["format"]["version"], 1);
  EXPECT_FALSE(old_doc["hmm"].contains("visual_deltas"));
}

// A feature mapping (frontend/feature_mapping.h) over the model's 3 cepstra: version 3,
// bit-exact; the same mapping over other frames, or in an older version's file, is refused.
TEST_P(RoundTrip, FeatureMappingIsVersionThreeAndBitExact) {
  Model model = test::random_model(GetParam(), 3, 2, 3, 1, 2, 17);
  FeatureMapping m;
  m.weights = Eigen::Vector3d(0.2, 0.3, 0.5);
  m.means = Eigen::MatrixXd::Random(3, 3);
  m.variances = Eigen::MatrixXd::Constant(3, 3, 0.7);
  m.offsets = Eigen::MatrixXd::Random(3, 3) * (0.1 + 0.2);
  model.mapping = m;
  const Result<SerializedModel> file = serialize_model(model);
  ASSERT_TRUE(file.ok()) << file.message();
  Json doc = Json::parse(file->json);
  EXPECT_EQ(doc["format"]["version"], 3);
  EXPECT_EQ(doc["feature_mapping"]["components"], 3);
  const Result<Model> loaded = load_model(file->json, file->blob);
  ASSERT_TRUE(loaded.ok()) << loaded.message();
  expect_bit_equal(model, *loaded);
  ASSERT_TRUE(loaded->mapping.has_value());
  EXPECT_TRUE(bit_equal(loaded->mapping->offsets, m.offsets));
  EXPECT_TRUE(bit_equal(loaded->mapping->means, m.means));
  EXPECT_TRUE(bit_equal(loaded->mapping->variances, m.variances));
  EXPECT_TRUE(bit_equal(loaded->mapping->weights, m.weights));
  const Result<SerializedModel> again = serialize_model(*loaded);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->json, file->json);
  EXPECT_EQ(again->blob, file->blob);

  doc["format"]["version"] = 2;
  const Result<Model> old = load_model(doc.dump(), file->blob);
  ASSERT_FALSE(old.ok());
  EXPECT_EQ(old.message(), "feature_mapping in a format.version 2 file, expected format.version 3");
  Model wide = model;
  wide.mapping->means = Eigen::MatrixXd::Zero(3, 4);
  wide.mapping->variances = Eigen::MatrixXd::Ones(3, 4);
  wide.mapping->offsets = Eigen::MatrixXd::Zero(3, 4);
  const Result<SerializedModel> refused = serialize_model(wide);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.message(), "feature_mapping.dim is 4, expected 3 (the MFCC frame's cepstra)");
}

INSTANTIATE_TEST_SUITE_P(Covariance, RoundTrip, ::testing::Values(CovarianceType::kFull, CovarianceType::kDiagonal),
                         [](const auto& info) { return info.param == CovarianceType::kFull ? "Full" : "Diagonal"; });

// A valid full model's file, and helpers to damage its JSON or blob.
class Rejects : public ::testing::Test {
 protected:
  void SetUp() override {
    const Result<SerializedModel> file = serialize_model(test::random_model(CovarianceType::kFull, 3, 2, 3, 0, 2, 7));
    ASSERT_TRUE(file.ok());
    json_ = file->json;
    blob_ = file->blob;
    doc_ = Json::parse(json_);
  }
  std::string load_error(const Json& doc, const std::string& blob) {
    const Result<Model> r = load_model(doc.dump(), blob);
    EXPECT_FALSE(r.ok()) << "loaded although damaged";
    return r.ok() ? std::string() : r.message();
  }
  std::string load_error(const std::string& blob) { return load_error(doc_, blob); }
  // Overwrites value `index` (flat, row-major) of the array at doc_["hmm"][name].
  std::string with_value(const std::string& name, std::int64_t index, double value) {
    std::string blob = blob_;
    const std::int64_t offset = doc_["hmm"][name]["offset"].get<std::int64_t>() + 8 * index;
    std::memcpy(&blob[offset], &value, 8);  // the test host is little-endian (x86, wasm)
    return blob;
  }
  std::string json_, blob_;
  Json doc_;
};

TEST_F(Rejects, TruncatedBlob) {
  const std::string truncated = blob_.substr(0, blob_.size() - 8);
  EXPECT_EQ(load_error(truncated), "blob is " + std::to_string(truncated.size()) + " bytes, blob.byte_length says " +
                                       std::to_string(blob_.size()) + " (truncated or wrong blob file?)");
  // Even when the declared length is adjusted to match, the last array no longer fits.
  Json doc = doc_;
  doc["blob"]["byte_length"] = truncated.size();
  const std::int64_t cov_offset = doc["hmm"]["covariances"]["offset"].get<std::int64_t>();
  EXPECT_EQ(load_error(doc, truncated), "blob is " + std::to_string(truncated.size()) +
                                            " bytes, hmm.covariances needs bytes " + std::to_string(cov_offset) + ".." +
                                            std::to_string(blob_.size()));
}

TEST_F(Rejects, WrongShape) {
  Json doc = doc_;
  doc["hmm"]["means"]["shape"] = {6, 4};
  EXPECT_EQ(load_error(doc, blob_), "hmm.means has shape [6, 4], expected [6, 5] (N*M, D)");
  doc = doc_;
  doc["hmm"]["states"] = 4;  // the arrays are for N = 3
  EXPECT_EQ(load_error(doc, blob_), "hmm.initial has shape [3], expected [4] (N)");
}

TEST_F(Rejects, NaN) {
  EXPECT_EQ(load_error(with_value("means", 5 * 2 + 3, std::nan(""))), "hmm.means[2, 3] is NaN, expected a finite number");
  EXPECT_EQ(load_error(with_value("covariances", 1, std::numeric_limits<double>::infinity())),
            "hmm.covariances[0, 0, 1] is infinite, expected a finite number");
}

TEST_F(Rejects, NonPositiveDefiniteCovariance) {
  // Component 4 (state 2, mixture 0): make Σ[0,0] negative, keeping it symmetric.
  EXPECT_EQ(load_error(with_value("covariances", 4 * 25 + 0, -1.0)),
            "hmm.covariance of state 2 mixture 0 (component 4) is not positive definite");
}

TEST_F(Rejects, UnknownVersion) {
  Json doc = doc_;
  doc["format"]["version"] = 4;
  EXPECT_EQ(load_error(doc, blob_), "format.version 4 is not supported (this build reads versions 1 to 3)");
  doc["format"]["version"] = 0;
  EXPECT_EQ(load_error(doc, blob_), "format.version 0 is not supported (this build reads versions 1 to 3)");
}

TEST_F(Rejects, VisualDeltasInAVersionOneFile) {
  Json doc = doc_;
  doc["hmm"]["visual_deltas"] = 1;  // K = 2 splits into a 1-dimensional track and its Δ
  EXPECT_EQ(load_error(doc, blob_), "hmm.visual_deltas is 1 in a format.version 1 file, expected format.version 2");
  doc["hmm"]["visual_deltas"] = 2;  // 2 is not a multiple of 3
  EXPECT_EQ(load_error(doc, blob_),
            "hmm.visual_dim 2 is not a multiple of 1 + hmm.visual_deltas = 3 (the track and its deltas)");
}

TEST_F(Rejects, RowsNotSummingToOne) {
  // Row 2 of A: scale entry [2, 0] so the row no longer sums to 1.
  double old = 0;
  std::memcpy(&old, &blob_[doc_["hmm"]["transition"]["offset"].get<std::int64_t>() + 8 * 6], 8);
  const std::string message = load_error(with_value("transition", 6, old - 0.07));
  EXPECT_EQ(message.rfind("hmm.transition row 2 sums to 0.93", 0), 0u) << message;
  EXPECT_NE(message.find(", expected 1"), std::string::npos) << message;
}

TEST_F(Rejects, StructuralDamage) {
  EXPECT_EQ(load_error(Json::parse("[1, 2]"), blob_), "the model document is array, expected an object");
  EXPECT_FALSE(load_model("{\"format\":", blob_).ok());
  Json doc = doc_;
  doc["hmm"].erase("weights");
  EXPECT_EQ(load_error(doc, blob_), "hmm.weights is missing");
  doc = doc_;
  doc["hmm"]["covariance"] = "spherical";
  EXPECT_EQ(load_error(doc, blob_), "hmm.covariance is \"spherical\", expected \"full\" or \"diagonal\"");
  doc = doc_;
  doc["hmm"]["states"] = 3.0;
  EXPECT_EQ(load_error(doc, blob_), "hmm.states is number, expected an integer");
  doc = doc_;
  doc["hmm"]["means"]["offset"] = std::numeric_limits<std::int64_t>::max();
  EXPECT_NE(load_error(doc, blob_).find("hmm.means needs bytes 9223372036854775807..beyond 2^63"), std::string::npos);
  doc = doc_;
  doc["hmm"]["means"]["byte_length"] = 8;
  EXPECT_EQ(load_error(doc, blob_), "hmm.means.byte_length is 8, expected 240 (8 bytes per float64 of shape [6, 5])");
}

TEST_F(Rejects, NonPositiveStddev) {
  std::string blob = blob_;
  const double zero = 0;
  std::memcpy(&blob[doc_["frontend"]["normalization"]["stddev"]["offset"].get<std::int64_t>() + 8], &zero, 8);
  EXPECT_EQ(load_error(blob), "frontend.normalization: stddev[1] = 0.000000, expected a finite value > 0");
}

TEST_F(Rejects, InconsistentSections) {
  Json doc = doc_;
  doc["frontend"]["mfcc"]["num_ceps"] = 4;
  EXPECT_EQ(load_error(doc, blob_), "frontend.cepstra is 3, expected 4 (mfcc.num_ceps + include_c0)");
  doc["frontend"]["cepstra"] = 4;
  doc["frontend"]["audio_dim"] = 4;
  EXPECT_EQ(load_error(doc, blob_), "frontend.normalization.mean has shape [3], expected [4] (cepstra or audio_dim)");
  Model model = test::random_model(CovarianceType::kFull, 2, 1, 3, 0, 2, 9);
  model.basis.components.conservativeResize(Eigen::NoChange, 1);
  const Result<SerializedModel> r = serialize_model(model);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.message(), "visual.num_components is 1 but hmm.visual_dim is 2 (the HMM's visual block must be the basis coefficients)");
}

TEST(SerializeModel, RefusesAFapMappingOfOtherMarks) {
  Model model = test::random_model(CovarianceType::kFull, 2, 1, 3, 0, 2, 9);
  test::add_fap_mapping(model, 9);
  model.basis.marks.names[6] = "tongue_tip";
  const Result<SerializedModel> r = serialize_model(model);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.message(), "fap_mapping.mark_names[6] is \"upper_lip_inner_mid\" but visual.mark_names[6] is \"tongue_tip\"");
}

TEST(SerializeModel, RefusesAModelThatWouldNotLoad) {
  Model model = test::random_model(CovarianceType::kDiagonal, 2, 2, 2, 0, 1, 3);
  model.av.hmm.covariances[1](0, 1) = 0.5;
  const Result<SerializedModel> r = serialize_model(model);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.message(), "hmm.covariance of state 0 mixture 1 (component 1) has non-zero off-diagonal entries, expected diagonal");
}

}  // namespace
}  // namespace avhmm
