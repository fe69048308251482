// The live engine on a random model (no ../shared needed): the latency contract against the
// framing's own arithmetic for symmetric and P:F contexts and several lags, block-size
// invariance, lag ≥ T equal to the batch chain, reset, finish, and the model's own
// streaming settings (lag, history, iterations, smoothing) as its defaults.
#include "avhmm/engine/lip_sync_engine.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "avhmm/frontend/mfcc.h"
#include "avhmm/inversion/invert_batch.h"
#include "avhmm/pipeline/audio_features.h"
#include "model/random_model.h"

namespace avhmm {
namespace {

constexpr double kRate = 16000;

// 1.6 s of a voiced, syllabic signal (120 Hz harmonics under a 3 Hz envelope).
std::vector<float> voice(double seconds = 1.6) {
  std::vector<float> x(static_cast<size_t>(seconds * kRate));
  for (size_t i = 0; i < x.size(); ++i) {
    const double t = i / kRate, env = std::pow(std::sin(M_PI * 3 * t), 2);
    double v = 0;
    for (int h = 1; h <= 12; ++h) v += std::sin(2 * M_PI * 120 * h * t + h) / h;
    x[i] = static_cast<float>(0.2 * env * v);
  }
  return x;
}

Model model_with(ContextWindow context, uint64_t seed = 5) {
  Model model = test::random_model(CovarianceType::kFull, 3, 2, 4, 0, 2, seed);
  // Re-shape the HMM's audio block for the context: 4 cepstra per stacked frame.
  const Model shaped = test::random_model(CovarianceType::kFull, 3, 2, 4 * context.width(), 0, 2, seed);
  model.av = shaped.av;
  model.context = context;
  return model;
}

struct EngineRun {
  std::vector<int> out_after;  // frames taken after each push
  Eigen::MatrixXd visual;      // [T, K]
};

EngineRun run(const Model& model, const std::vector<float>& x, size_t block, const LipSyncEngineOptions& options,
        LipSyncEngine* reuse = nullptr) {
  std::optional<LipSyncEngine> own;
  if (!reuse) {
    auto created = LipSyncEngine::Create(model, kRate, options);
    EXPECT_TRUE(created.ok()) << created.message();
    own.emplace(std::move(created).value());
  }
  LipSyncEngine& engine = reuse ? *reuse : *own;
  EngineRun r;
  std::vector<Eigen::VectorXd> frames;
  auto take = [&] {
    while (engine.frames_ready() > 0) {
      const LipSyncFrame f = engine.take_frame();
      EXPECT_EQ(f.index, static_cast<int64_t>(frames.size()));
      frames.push_back(f.visual);
    }
  };
  for (size_t i = 0; i < x.size(); i += block) {
    EXPECT_TRUE(engine.push(x.data() + i, std::min(block, x.size() - i)).ok());
    take();
    r.out_after.push_back(static_cast<int>(frames.size()));
  }
  EXPECT_TRUE(engine.finish().ok());
  take();
  r.visual.resize(static_cast<Eigen::Index>(frames.size()), model.basis.num_components());
  for (size_t t = 0; t < frames.size(); ++t) r.visual.row(static_cast<Eigen::Index>(t)) = frames[t].transpose();
  return r;
}

TEST(LipSyncEngine, FramesComeOutWhenTheFramingSaysTheyCan) {
  const std::vector<float> x = voice();
  MfccOptions at_rate = Model{}.mfcc;
  at_rate.sample_rate_hz = kRate;
  const MfccFraming framing = *make_framing(at_rate);
  for (ContextWindow context : {ContextWindow{3, 3}, ContextWindow{3, 1}, ContextWindow{2, 0}}) {
    for (int lag : {0, 2}) {
      const Model model = model_with(context);
      LipSyncEngineOptions options;
      options.inversion.lag_frames = lag;
      const size_t block = 128;
      const EngineRun r = run(model, x, block, options);
      // Frame t needs MFCC frame t + F + L, whose window ends at sample first_sample(·) + W.
      for (size_t k = 0; k < r.out_after.size(); ++k) {
        const int64_t pushed = static_cast<int64_t>(std::min(x.size(), (k + 1) * block));
        int64_t due = 0;
        while (framing.first_sample(due + context.future + lag) + framing.window_length <= pushed) ++due;
        ASSERT_EQ(r.out_after[k], due) << context_name(context) << " L=" << lag << " after " << pushed << " samples";
      }
      EXPECT_EQ(r.visual.rows(), framing.num_frames(static_cast<int64_t>(x.size())));
      auto engine = LipSyncEngine::Create(model, kRate, options);
      EXPECT_DOUBLE_EQ(engine->latency_frames(), lag + context.future + 0.5 * framing.window_length / framing.hop_samples);
      EXPECT_DOUBLE_EQ(streaming_latency_frames(model, lag), lag + context.future + 1.0);  // window: two hops
    }
  }
}

TEST(LipSyncEngine, BlockSizeDoesNotChangeAnyBit) {
  const std::vector<float> x = voice();
  const Model model = model_with({3, 1});
  LipSyncEngineOptions options;
  options.inversion.lag_frames = 1;
  options.inversion.em.smoothing_sigma_frames = 1.0;
  const Eigen::MatrixXd reference = run(model, x, x.size(), options).visual;
  for (size_t block : {1u, 127u, 128u, 4096u}) EXPECT_EQ(run(model, x, block, options).visual, reference) << block;
}

TEST(LipSyncEngine, LagBeyondTheUtteranceIsTheBatchChain) {
  const std::vector<float> x = voice();
  for (double sigma : {0.0, 1.0}) {
    Model model = model_with({2, 1});
    model.inversion.smoothing_sigma_frames = sigma;
    LipSyncEngineOptions options = LipSyncEngineOptions::ForModel(model);
    options.inversion.lag_frames = 1000;
    const Eigen::MatrixXd streamed = run(model, x, 128, options).visual;
    // The batch chain, written out: MFCC at the input rate → normalise → stack → terms → EM.
    auto mfcc = mfcc_at_rate(x.data(), x.size(), kRate, model.mfcc);
    ASSERT_TRUE(mfcc.ok()) << mfcc.message();
    auto observations = audio_observations(*mfcc, &*model.normalization, model.context);
    ASSERT_TRUE(observations.ok()) << observations.message();
    const ConditionalModel conditional = *make_conditional_model(model.av);
    auto batch = invert_batch(conditional, *compute_audio_terms(conditional, *observations), options.inversion.em);
    ASSERT_TRUE(batch.ok()) << batch.message();
    EXPECT_EQ(streamed, batch->visual) << "sigma " << sigma;  // bit for bit
  }
}

TEST(LipSyncEngine, ResetStartsAgainAsNew) {
  const std::vector<float> x = voice(1.0), y = voice(1.3);
  const Model model = model_with({3, 1});
  LipSyncEngineOptions options;
  options.inversion.lag_frames = 0;
  auto engine = LipSyncEngine::Create(model, kRate, options);
  ASSERT_TRUE(engine.ok());
  run(model, y, 500, options, &*engine);  // another signal first
  engine->reset();
  EXPECT_EQ(run(model, x, 128, options, &*engine).visual, run(model, x, 128, options).visual);
}

TEST(LipSyncEngine, TakesTheModelsOwnStreamingSettings) {
  Model model = model_with({3, 1});
  LipSyncEngineOptions defaults = LipSyncEngineOptions::ForModel(model);
  EXPECT_EQ(defaults.inversion.lag_frames, StreamingInversionOptions{}.lag_frames);
  EXPECT_EQ(defaults.inversion.history_frames, StreamingInversionOptions{}.history_frames);
  model.inversion.lag_frames = 0;
  model.inversion.history_frames = 0;
  model.inversion.iterations = 1;
  model.inversion.smoothing_sigma_frames = 0.5;
  const LipSyncEngineOptions own = LipSyncEngineOptions::ForModel(model);
  EXPECT_EQ(own.inversion.lag_frames, 0);
  EXPECT_EQ(own.inversion.history_frames, 0);
  EXPECT_EQ(own.inversion.em.max_iterations, 1);
  EXPECT_EQ(own.inversion.em.smoothing_sigma_frames, 0.5);
  EXPECT_EQ(batch_inversion_options(model).smoothing_sigma_frames, 0.5);
  EXPECT_EQ(batch_inversion_options(model).max_iterations, InversionOptions{}.max_iterations);  // batch keeps its own
  // The engine runs them: lag 0 means a frame per hop as soon as its look-ahead is in.
  auto engine = LipSyncEngine::Create(model, kRate, own);
  ASSERT_TRUE(engine.ok());
  EXPECT_NEAR(engine->latency_frames(), 0 + 1 + 1.0, 1e-3);  // half a 1067-sample window at 16 kHz
  const EngineRun r = run(model, voice(), 128, own);
  EXPECT_TRUE(r.visual.allFinite());
}

// The wake-up contract the page's worker relies on: pushing fewer samples than
// samples_until_next_frame() never makes a frame ready, and once frames flow each one comes
// exactly one hop (the framing's own arithmetic) after the previous, at that count.
TEST(LipSyncEngine, SamplesUntilNextFrameIsWhenTheNextFrameCanComeOut) {
  const std::vector<float> x = voice();
  for (double rate : {kRate, 44100.0}) {
    const Model model = model_with(ContextWindow{3, 1});
    auto created = LipSyncEngine::Create(model, rate);
    ASSERT_TRUE(created.ok()) << created.message();
    LipSyncEngine& engine = *created;
    MfccOptions at_rate = model.mfcc;
    at_rate.sample_rate_hz = rate;
    const double hop = make_framing(at_rate)->hop_samples;
    std::vector<float> signal(static_cast<size_t>(1.6 * rate));
    for (size_t i = 0; i < signal.size(); ++i) signal[i] = x[i * x.size() / signal.size()];
    size_t pos = 0, frames = 0;
    std::vector<int64_t> gaps;  // samples between consecutive frames once they flow
    while (true) {
      const int64_t need = engine.samples_until_next_frame();
      ASSERT_GE(need, 1);
      if (pos + static_cast<size_t>(need) > signal.size()) break;
      // need − 1 samples, in two pieces: no frame yet.
      const size_t first = static_cast<size_t>(need - 1) / 2, second = static_cast<size_t>(need - 1) - first;
      ASSERT_TRUE(engine.push(signal.data() + pos, first).ok());
      ASSERT_TRUE(engine.push(signal.data() + pos + first, second).ok());
      ASSERT_EQ(engine.frames_ready(), 0u) << "a frame came out " << need - 1 << " samples into a wait of " << need;
      ASSERT_TRUE(engine.push(signal.data() + pos + need - 1, 1).ok());
      pos += static_cast<size_t>(need);
      if (engine.frames_ready() > 0) {
        EXPECT_EQ(engine.frames_ready(), 1u);
        engine.take_frame();
        if (frames++ > 0) gaps.push_back(need);
      }
    }
    ASSERT_GT(gaps.size(), 30u);
    for (int64_t g : gaps) EXPECT_NEAR(static_cast<double>(g), hop, 1.0) << "rate " << rate;
    ASSERT_TRUE(engine.finish().ok());
    EXPECT_EQ(engine.samples_until_next_frame(), 0);
  }
}

}  // namespace
}  // namespace avhmm
