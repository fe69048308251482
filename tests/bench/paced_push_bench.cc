// What real-time pacing alone does to the live engine's cost (not a test): the same WAV
// pushed into LipSyncEngine one frame hop at a time (at 48 kHz and 25 fps, 1920 samples, one
// frame each), three ways, and the wall time of every push measured:
//   back to back   pushes one after the other, as the page benchmark's full-speed part does;
//   sleep-paced    one push per hop of real time, the thread asleep in between (the page's
//                  worker waits on Atomics.wait the same way);
//   spin-paced     the same pacing with the thread spinning on the clock in between.
// Prints per mode the median and 90th percentile µs per push and the mean in ms per second of
// audio, the figure the page's meter shows. Identical work in all three: any difference is
// what the wait does to caches, TLBs and clocks on this machine (docs/performance.md).
//
//   avhmm_paced_push_bench MODEL.json IN.wav [SECONDS=20]
// Try GLIBC_TUNABLES=glibc.malloc.hugetlb=1 to back the engine's heap with transparent huge pages.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "avhmm/engine/lip_sync_engine.h"
#include "avhmm/io/audio_file.h"
#include "avhmm/io/model_file.h"

using Clock = std::chrono::steady_clock;
using namespace avhmm;

namespace {

enum class Pacing { kBackToBack, kSleep, kSpin };
const char* pacing_name(Pacing p) {
  return p == Pacing::kBackToBack ? "back to back" : p == Pacing::kSleep ? "sleep-paced" : "spin-paced";
}

struct Run {
  std::vector<double> push_us;  // per push that made a frame
  double audio_s = 0, engine_s = 0;
};

Run run(const Model& model, const std::vector<float>& x, double rate, double seconds, Pacing pacing) {
  auto engine = LipSyncEngine::Create(model, rate);
  if (!engine.ok()) {
    std::fprintf(stderr, "%s\n", engine.message().c_str());
    std::exit(1);
  }
  const auto hop = Clock::duration(std::chrono::nanoseconds(static_cast<int64_t>(1e9 / engine->frame_rate_hz())));
  const size_t total = std::min(x.size(), static_cast<size_t>(seconds * rate));
  Run r;
  size_t pos = 0;
  auto due = Clock::now();
  while (pos < total) {
    const size_t n = std::min<size_t>(static_cast<size_t>(engine->samples_until_next_frame()), total - pos);
    if (pacing == Pacing::kSleep) {
      std::this_thread::sleep_until(due);
    } else if (pacing == Pacing::kSpin) {
      while (Clock::now() < due) {
      }
    }
    const auto start = Clock::now();
    if (!engine->push(x.data() + pos, n).ok()) std::exit(1);
    while (engine->frames_ready() > 0) engine->take_frame();
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - start).count();
    pos += n;
    r.push_us.push_back(us);
    r.engine_s += us * 1e-6;
    due += hop;
  }
  r.audio_s = static_cast<double>(total) / rate;
  return r;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s MODEL.json IN.wav [SECONDS=20]\n", argv[0]);
    return 2;
  }
  auto model = io::read_model_file(argv[1]);
  auto audio = io::read_audio(argv[2]);
  if (!model.ok() || !audio.ok()) {
    std::fprintf(stderr, "%s\n", (!model.ok() ? model.message() : audio.message()).c_str());
    return 1;
  }
  const double seconds = argc > 3 ? std::atof(argv[3]) : 20;
  const std::vector<float>& x = audio->samples;
  std::printf("%s, %s at %g Hz, %g s per mode, one push per frame hop\n", argv[1], argv[2], audio->sample_rate_hz,
              seconds);
  run(*model, x, audio->sample_rate_hz, 2, Pacing::kBackToBack);  // warm-up
  for (Pacing p : {Pacing::kBackToBack, Pacing::kSleep, Pacing::kSpin, Pacing::kBackToBack}) {
    const Run r = run(*model, x, audio->sample_rate_hz, seconds, p);
    std::printf("  %-13s median %6.1f us, p90 %6.1f us per push; %.2f ms per s of audio\n", pacing_name(p),
                percentile(r.push_us, 0.5), percentile(r.push_us, 0.9), 1000 * r.engine_s / r.audio_s);
  }
  return 0;
}
