// The live engine's CPU per second of audio, stage by stage (not a test): for a model and one
// or more 16-bit mono WAVs (e.g. the same speech resampled to 44.1/48 kHz by sox), the steady
// state cost of each part of LipSyncEngine::push in 128-sample blocks, in ms per second of
// audio: sample conditioning, the FFT, the rest of the MFCC, normalisation, context stacking,
// the audio terms, the streaming EM (lag L, history H, K iterations; swept), marks + FAPs,
// and the whole engine. Then a prototype of decimating the input by an integer factor with a
// polyphase windowed-sinc FIR before the front end: its own cost, the engine's cost at the
// lower rate, and how far the visual track moves (against the native-rate track). Every part
// runs REPEATS times over the whole file after a warm-up; the fastest run counts (median in
// brackets). Depends on the core only, so it builds for wasm too:
//
//   avhmm_live_engine_bench MODEL.json IN.wav [IN2.wav ...]         (REPEATS=5 in the environment)
//   em++ ... tests/bench/live_engine_bench.cc libavhmm_core.a -sNODERAWFS=1 (see the report)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "avhmm/engine/lip_sync_engine.h"
#include "avhmm/fap/fap_compute.h"
#include "avhmm/frontend/context.h"
#include "avhmm/frontend/mfcc.h"
#include "avhmm/frontend/normalization.h"
#include "avhmm/frontend/real_fft.h"
#include "avhmm/inversion/conditional_model.h"
#include "avhmm/inversion/streaming_inverter.h"
#include "avhmm/model/model.h"
#include "avhmm/visual/visual_basis.h"

using Clock = std::chrono::steady_clock;
using namespace avhmm;

namespace {

int repeats = 5;
volatile double sink = 0;

struct Timing {
  double fastest, median;  // seconds
};

template <class F>
Timing timing_of(F&& f) {
  f();  // warm-up (caches, allocations, and in wasm the tier-up)
  std::vector<double> runs;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = Clock::now();
    f();
    runs.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  std::sort(runs.begin(), runs.end());
  return {runs.front(), runs[runs.size() / 2]};
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// 16-bit PCM WAV → mono floats x/32768 (channels averaged), rate.
bool read_wav16(const std::string& path, std::vector<float>& out, double& rate) {
  const std::string b = read_file(path);
  auto u32 = [&](size_t p) { uint32_t v; std::memcpy(&v, b.data() + p, 4); return v; };
  auto u16 = [&](size_t p) { uint16_t v; std::memcpy(&v, b.data() + p, 2); return v; };
  if (b.size() < 44 || b.compare(0, 4, "RIFF") || b.compare(8, 4, "WAVE")) return false;
  int channels = 0, bits = 0;
  for (size_t p = 12; p + 8 <= b.size();) {
    const uint32_t size = u32(p + 4);
    if (!b.compare(p, 4, "fmt ")) {
      channels = u16(p + 10);
      rate = u32(p + 12);
      bits = u16(p + 22);
    } else if (!b.compare(p, 4, "data")) {
      if (bits != 16 || channels < 1) return false;
      const size_t frames = std::min<size_t>(size, b.size() - p - 8) / (2 * channels);
      out.assign(frames, 0.0f);
      for (size_t i = 0; i < frames; ++i) {
        float sum = 0;
        for (int c = 0; c < channels; ++c) {
          int16_t v;
          std::memcpy(&v, b.data() + p + 8 + 2 * (i * channels + c), 2);
          sum += v / 32768.0f;
        }
        out[i] = sum / channels;
      }
      return true;
    }
    p += 8 + size + (size & 1);
  }
  return false;
}

double bessel_i0(double x) {
  double sum = 1, term = 1;
  for (int k = 1; k < 50; ++k) {
    term *= (x / (2 * k)) * (x / (2 * k));
    sum += term;
  }
  return sum;
}

// Decimation by an integer factor D: a Kaiser-windowed sinc low-pass (cut-off cutoff_hz, beta
// 8, ~80 dB), evaluated only at every D-th output sample (the polyphase form of filter then
// drop), streaming over blocks of any size. Output at rate fs / D, same scale.
class Decimator {
 public:
  Decimator(int factor, int taps, double rate, double cutoff_hz) : d_(factor), h_(taps), history_(taps - 1, 0.0f) {
    const double fc = cutoff_hz / rate, beta = 8.0, mid = 0.5 * (taps - 1);
    double sum = 0;
    for (int i = 0; i < taps; ++i) {
      const double x = i - mid;
      const double sinc = x == 0 ? 2 * fc : std::sin(2 * M_PI * fc * x) / (M_PI * x);
      const double r = 2.0 * x / (taps - 1);
      h_[i] = static_cast<float>(sinc * bessel_i0(beta * std::sqrt(std::max(0.0, 1 - r * r))) / bessel_i0(beta));
      sum += h_[i];
    }
    for (float& v : h_) v = static_cast<float>(v / sum);
    std::reverse(h_.begin(), h_.end());  // so that out = Σ h_[i] · buffer[start + i]
  }
  // n samples in → the outputs appended to out (reuses out's capacity).
  void process(const float* x, size_t n, std::vector<float>& out) {
    out.clear();
    const size_t taps = h_.size();
    buffer_.resize(history_.size() + n);
    std::copy(history_.begin(), history_.end(), buffer_.begin());
    std::copy(x, x + n, buffer_.begin() + history_.size());
    // The next output's last input sample is buffer_[phase_ + taps - 1].
    size_t start = phase_;
    for (; start + taps <= buffer_.size(); start += d_) {
      float acc = 0;
      const float* b = buffer_.data() + start;
      for (size_t i = 0; i < taps; ++i) acc += h_[i] * b[i];
      out.push_back(acc);
    }
    phase_ = start - (buffer_.size() - history_.size());
    std::copy(buffer_.end() - history_.size(), buffer_.end(), history_.begin());
  }

 private:
  size_t d_;
  std::vector<float> h_, history_, buffer_;
  size_t phase_ = 0;
};

void line(const char* what, const Timing& t, double audio_s) {
  std::printf("  %-54s %8.3f ms/s  (%.3f)\n", what, 1000 * t.fastest / audio_s, 1000 * t.median / audio_s);
}

// The engine's visual track over a whole signal in 128-sample blocks (rows: frames).
std::vector<Eigen::VectorXd> engine_track(const Model& model, double rate, const float* x, size_t n,
                                          const LipSyncEngineOptions& options) {
  auto engine = LipSyncEngine::Create(model, rate, options);
  std::vector<Eigen::VectorXd> track;
  for (size_t i = 0; i < n; i += 128) {
    (void)engine->push(x + i, std::min<size_t>(128, n - i));
    while (engine->frames_ready()) track.push_back(engine->take_frame().visual);
  }
  (void)engine->finish();
  while (engine->frames_ready()) track.push_back(engine->take_frame().visual);
  return track;
}

// Per visual dimension: correlation of a with b, and RMS(a − b) / std(b).
void compare_tracks(const char* what, const std::vector<Eigen::VectorXd>& a, const std::vector<Eigen::VectorXd>& b) {
  const size_t T = std::min(a.size(), b.size());
  if (T < 2) return;
  std::printf("  %-40s", what);
  for (Eigen::Index k = 0; k < a[0].size(); ++k) {
    double ma = 0, mb = 0;
    for (size_t t = 0; t < T; ++t) ma += a[t][k], mb += b[t][k];
    ma /= T, mb /= T;
    double sab = 0, saa = 0, sbb = 0, sd = 0;
    for (size_t t = 0; t < T; ++t) {
      const double da = a[t][k] - ma, db = b[t][k] - mb;
      sab += da * db, saa += da * da, sbb += db * db;
      sd += (a[t][k] - b[t][k]) * (a[t][k] - b[t][k]);
    }
    std::printf("  o_v%ld: r %.4f, rms diff %.3f std", static_cast<long>(k), sab / std::sqrt(saa * sbb), std::sqrt(sd / sbb));
  }
  std::printf("  (%zu frames)\n", T);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s MODEL.json IN.wav [IN2.wav ...]\n", argv[0]);
    return 2;
  }
  if (const char* r = std::getenv("REPEATS")) repeats = std::max(1, std::atoi(r));
  std::string model_path = argv[1];
  const std::string blob_path = model_path.substr(0, model_path.size() - 5) + ".bin";
  const std::string json = read_file(model_path), blob = read_file(blob_path);
  auto loaded = load_model(json, blob);
  if (!loaded.ok()) {
    std::fprintf(stderr, "%s\n", loaded.message().c_str());
    return 1;
  }
  const Model& model = *loaded;
  const LipSyncEngineOptions defaults = LipSyncEngineOptions::ForModel(model);
  std::printf("model %s: N=%d M=%d, audio dim %d, K=%d, context %d:%d, lag %d, H %d, %d EM iterations; best of %d runs\n",
              model_path.c_str(), model.av.hmm.num_states(), model.av.hmm.num_mixtures(), model.av.audio_dim,
              model.av.visual_dim(), model.context.past, model.context.future, defaults.inversion.lag_frames,
              defaults.inversion.history_frames, defaults.inversion.em.max_iterations, repeats);
  {
    std::printf("real FFT + magnitudes, per call:");
    for (int n : {512, 1024, 2048, 4096}) {
      RealFft fft(n);
      std::vector<double> in(n), out(n / 2 + 1);
      for (int i = 0; i < n; ++i) in[i] = std::sin(0.1 * i) * (i % 7);
      const int calls = 2000;
      const Timing t = timing_of([&] { for (int c = 0; c < calls; ++c) fft.magnitudes(in.data(), out.data()); sink += out[3]; });
      std::printf("  %d: %.1f us", n, 1e6 * t.fastest / calls);
    }
    std::printf("\n");
  }
  for (int a = 2; a < argc; ++a) {
    std::vector<float> x;
    double rate = 0;
    if (!read_wav16(argv[a], x, rate)) {
      std::fprintf(stderr, "%s: not a 16-bit PCM WAV\n", argv[a]);
      return 1;
    }
    const size_t n = x.size();
    const double audio_s = n / rate;
    MfccOptions mo = model.mfcc;
    mo.sample_rate_hz = rate;
    auto computer = MfccComputer::Create(mo);
    const MfccFraming framing = computer->framing();
    std::printf("\n%s: %.1f s at %.0f Hz; MFCC window %d samples, FFT %d, hop %.1f\n", argv[a], audio_s, rate,
                framing.window_length, framing.fft_length, framing.hop_samples);

    // Front end, stage by stage.
    std::vector<double> conditioned(n);
    const Timing t_cond = timing_of([&] {
      SampleConditioner c(mo);
      for (size_t i = 0; i < n; i += 128) c.process(x.data() + i, std::min<size_t>(128, n - i), conditioned.data() + i);
    });
    const int64_t T = framing.num_frames(static_cast<int64_t>(n));
    const int C = computer->num_coefficients();
    std::vector<double> frame(framing.window_length, 0.0), coeffs(C);
    RealFft fft(framing.fft_length);
    std::vector<double> fft_in(framing.fft_length, 0.0), mags(framing.fft_length / 2 + 1);
    const Timing t_fft = timing_of([&] {
      for (int64_t t = 1; t + 1 < T; ++t) {
        std::copy_n(conditioned.data() + framing.first_sample(t), framing.window_length, fft_in.data());
        fft.magnitudes(fft_in.data(), mags.data());
      }
      sink += mags[1];
    });
    const Timing t_frame = timing_of([&] {  // window + FFT + filterbank + log + DCT
      for (int64_t t = 1; t + 1 < T; ++t) computer->compute(conditioned.data() + framing.first_sample(t), coeffs.data());
      sink += coeffs[0];
    });
    Eigen::MatrixXd mfcc(C, T);
    int64_t got = 0;
    const Timing t_stream = timing_of([&] {
      auto s = MfccStream::Create(mo);
      got = 0;
      for (size_t i = 0; i < n; i += 128) {
        (void)s->accept(x.data() + i, std::min<size_t>(128, n - i));
        while (s->frames_ready()) s->pop_frame(mfcc.col(got++));
      }
    });
    mfcc.conservativeResize(Eigen::NoChange, got);
    Eigen::MatrixXd normalized = mfcc;
    const Timing t_norm = timing_of([&] {
      auto norm = RunningNormalizer::Create(*model.normalization);
      normalized = mfcc;
      for (Eigen::Index t = 0; t < got; ++t) (void)norm->apply(normalized.col(t));
    });
    Eigen::MatrixXd stacked(C * model.context.width(), got);
    int64_t popped = 0;
    const Timing t_ctx = timing_of([&] {
      auto ctx = ContextStream::Create(C, model.context);
      popped = 0;
      for (Eigen::Index t = 0; t < got; ++t) {
        (void)ctx->push(normalized.col(t));
        while (ctx->pop(stacked.col(popped))) ++popped;
      }
    });
    stacked.conservativeResize(Eigen::NoChange, popped);
    std::printf(" front end (%lld frames, %.1f per s):\n", static_cast<long long>(got), got / audio_s);
    line("sample conditioning (scale, pre-emphasis)", t_cond, audio_s);
    line("real FFT + magnitudes", t_fft, audio_s);
    line("MfccComputer::compute (window+FFT+mel+log+DCT)", t_frame, audio_s);
    line("MfccStream (all of the MFCC, 128-sample blocks)", t_stream, audio_s);
    line("normalisation (RunningNormalizer)", t_norm, audio_s);
    line("context stacking (ContextStream)", t_ctx, audio_s);

    // Inversion stages on the stacked frames.
    const ConditionalModel conditional = *make_conditional_model(model.av);
    AudioTerms one;
    one.weighted_audio_log_density.resize(conditional.num_components(), 1);
    one.conditional_means.resize(conditional.num_components() * conditional.visual_dim, 1);
    const Timing t_terms = timing_of([&] {
      for (Eigen::Index t = 0; t < popped; ++t) (void)compute_audio_terms_at(conditional, stacked.col(t).transpose(), one, 0);
      sink += one.weighted_audio_log_density(0, 0);
    });
    std::printf(" inversion (%lld frames):\n", static_cast<long long>(popped));
    line("audio terms (16 comps: distance + conditional means)", t_terms, audio_s);
    std::vector<Eigen::VectorXd> decided;
    struct Setting { int iterations, history; };
    for (Setting s : {Setting{5, 10}, Setting{3, 10}, Setting{2, 10}, Setting{1, 10}, Setting{5, 5}, Setting{3, 5},
                      Setting{2, 5}, Setting{5, 3}, Setting{3, 3}, Setting{2, 3}, Setting{1, 3}, Setting{1, 0}}) {
      StreamingInversionOptions o = defaults.inversion;
      o.em.max_iterations = s.iterations;
      o.history_frames = s.history;
      const Timing t = timing_of([&] {
        auto inv = StreamingInverter::Create(conditional, o);
        decided.clear();
        for (Eigen::Index t = 0; t < popped; ++t) {
          (void)inv->accept(stacked.col(t));
          while (inv->frames_ready()) decided.push_back(inv->take_frame());
        }
      });
      char what[120];
      std::snprintf(what, sizeof what, "StreamingInverter::accept, K=%d H=%d L=%d (terms incl.)", s.iterations, s.history,
                    o.lag_frames);
      line(what, t, audio_s);
    }
    {  // marks + FAPs of each decided frame
      Eigen::VectorXd marks;
      const Timing t = timing_of([&] {
        for (const Eigen::VectorXd& v : decided) {
          marks = reconstruct_faces(model.basis, v.transpose()).row(0).transpose();
          if (model.fap) sink += compute_faps(*model.fap, marks)->value[2];
        }
      });
      line("marks (f0 + U o_v) + FAPs", t, audio_s);
    }
    // The whole engine, as the binding drives it (push 128 samples, take every ready frame).
    const auto whole_engine = [&](size_t block) {
      return timing_of([&] {
        auto e = LipSyncEngine::Create(model, rate, defaults);
        for (size_t i = 0; i < n; i += block) {
          (void)e->push(x.data() + i, std::min(block, n - i));
          while (e->frames_ready()) sink += e->take_frame().visual[0];
        }
      });
    };
    line("LipSyncEngine::push, 128-sample blocks (all of it)", whole_engine(128), audio_s);
    line("LipSyncEngine::push, 512-sample blocks", whole_engine(512), audio_s);

    // Decimation before the front end (prototype): factor D, taps, cut-off.
    if (rate > 22050) {
      const std::vector<Eigen::VectorXd> native = engine_track(model, rate, x.data(), n, defaults);
      struct Dec { int factor, taps; double cutoff; };
      std::vector<Dec> decs;
      if (std::fmod(rate, 44100) == 0) decs = {{3, 60, 7350}, {4, 216, 5512}};
      else decs = {{3, 48, 8000}, {4, 248, 6000}};
      for (Dec d : decs) {
        std::vector<float> y, block;
        const Timing t_dec = timing_of([&] {
          Decimator dec(d.factor, d.taps, rate, d.cutoff);
          y.clear();
          for (size_t i = 0; i < n; i += 128) {
            dec.process(x.data() + i, std::min<size_t>(128, n - i), block);
            y.insert(y.end(), block.begin(), block.end());
          }
        });
        const double low = rate / d.factor;
        const Timing t_low = timing_of([&] {
          auto e = LipSyncEngine::Create(model, low, defaults);
          for (size_t i = 0; i < y.size(); i += 128) {
            (void)e->push(y.data() + i, std::min<size_t>(128, y.size() - i));
            while (e->frames_ready()) sink += e->take_frame().visual[0];
          }
        });
        MfccOptions lo = model.mfcc;
        lo.sample_rate_hz = low;
        const MfccFraming lf = MfccComputer::Create(lo)->framing();
        char what[160];
        std::snprintf(what, sizeof what, "decimate /%d -> %.0f Hz (%d-tap FIR, cut-off %.0f Hz)", d.factor, low, d.taps,
                      d.cutoff);
        line(what, t_dec, audio_s);
        std::snprintf(what, sizeof what, "  then the engine at %.0f Hz (FFT %d)", low, lf.fft_length);
        line(what, t_low, audio_s);
        // The FIR delays by (taps-1)/2 input samples: shift the decimated signal back so the
        // frames line up (drop the delay's worth of output; sub-sample remainder ignored).
        const size_t delay = static_cast<size_t>(std::lround((d.taps - 1) / 2.0 / d.factor));
        const std::vector<Eigen::VectorXd> decimated = engine_track(model, low, y.data() + delay, y.size() - delay, defaults);
        std::snprintf(what, sizeof what, "track /%d vs native rate:", d.factor);
        compare_tracks(what, decimated, native);
      }
    }
  }
  return 0;
}
