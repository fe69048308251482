// MFCC throughput of the native core (not a test): offline compute_mfcc and the streaming
// MfccStream fed 128-sample blocks (an AudioWorklet quantum), on the peers' settings
// (W = 736, NFFT 1024, 26 bands, c0..c12). Prints TIMING lines like the shared peers:
// inner = samples → coefficient matrix, best of REPEAT (default 3) and the first run.
//
//   avhmm_mfcc_bench IN.wav        (tests/bench/bench_mfcc.sh runs it beside the peers)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "avhmm/frontend/mfcc.h"
#include "avhmm/io/audio_file.h"

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

template <class F>
void timed(const char* mode, int repeat, double audio_s, const long& frames, F&& run) {
  double first = 0, best = 1e300;
  for (int r = 0; r < repeat; ++r) {
    const double t0 = now_s();
    run();
    const double d = now_s() - t0;
    if (r == 0) first = d;
    best = std::min(best, d);
  }
  std::printf("TIMING peer=avhmm-native mode=%s audio_s=%.3f frames=%ld inner_first_s=%.4f inner_s=%.4f "
              "rtf_inner=%.1f rtf_inner_first=%.1f\n",
              mode, audio_s, frames, first, best, audio_s / best, audio_s / first);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: avhmm_mfcc_bench IN.wav  (env REPEAT, default 3)\n");
    return 2;
  }
  const int repeat = std::max(1, std::getenv("REPEAT") ? std::atoi(std::getenv("REPEAT")) : 3);
  avhmm::Result<avhmm::io::Audio> audio = avhmm::io::read_audio(argv[1]);
  if (!audio.ok()) {
    std::fprintf(stderr, "%s\n", audio.message().c_str());
    return 1;
  }
  avhmm::MfccOptions o;
  o.sample_rate_hz = audio->sample_rate_hz;
  o.window_length_s = 736.0 / 11025.0;  // the peers' W at 11025 Hz
  o.num_ceps = 12;
  o.include_c0 = true;
  const std::vector<float>& x = audio->samples;
  const double audio_s = x.size() / audio->sample_rate_hz;
  long frames = 0;

  timed("offline", repeat, audio_s, frames, [&] {
    avhmm::Result<Eigen::MatrixXd> c = avhmm::compute_mfcc(x.data(), x.size(), o);
    if (!c.ok()) std::abort();
    frames = static_cast<long>(c->rows());
  });
  Eigen::MatrixXd sink;
  timed("stream128", repeat, audio_s, frames, [&] {
    avhmm::Result<avhmm::MfccStream> s = avhmm::MfccStream::Create(o);
    sink.resize(s->framing().num_frames(static_cast<int64_t>(x.size())), s->num_coefficients());
    Eigen::VectorXd f(s->num_coefficients());
    Eigen::Index t = 0;
    for (size_t pos = 0; pos < x.size(); pos += 128) {
      if (!s->accept(x.data() + pos, std::min<size_t>(128, x.size() - pos)).ok()) std::abort();
      while (s->pop_frame(f)) sink.row(t++) = f.transpose();
    }
    if (!s->finish().ok()) std::abort();
    while (s->pop_frame(f)) sink.row(t++) = f.transpose();
    frames = static_cast<long>(t);
  });
  return 0;
}
