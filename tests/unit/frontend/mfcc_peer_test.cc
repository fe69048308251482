// MFCC against independent expectations on real speech: the numpy reference peer
// (../shared/peers/mfcc_numpy.py, HTK arithmetic) with matched settings, and rate
// invariance between 11025 Hz audio and the same audio resampled to 44.1 kHz (soxr).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "avhmm/frontend/mfcc.h"
#include "avhmm/io/audio_file.h"
#include "test_support.h"

namespace avhmm {
namespace {

const char* kWav = "peers/data/digits_es_11025.wav";

double correlation(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::ArrayXd x = a.array() - a.mean(), y = b.array() - b.mean();
  return (x * y).sum() / std::sqrt((x * x).sum() * (y * y).sum());
}

// The peer's CSV: no header, one row per frame.
Eigen::MatrixXd read_plain_csv(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  Eigen::MatrixXd m(rows.size(), rows.empty() ? 0 : rows[0].size());
  for (size_t r = 0; r < rows.size(); ++r)
    for (size_t c = 0; c < rows[r].size(); ++c) m(r, c) = rows[r][c];
  return m;
}

TEST(MfccPeer, MatchesNumpyReferenceOnSpeech) {
  AVHMM_REQUIRE_SHARED(kWav);
  if (!std::filesystem::exists("/usr/bin/python3")) GTEST_SKIP() << "needs /usr/bin/python3 (with numpy)";
  const std::string wav = test::shared_dir() + "/" + kWav;
  const std::filesystem::path work = std::filesystem::temp_directory_path() /
                                     ("avhmm-mfcc-peer-" + std::to_string(::getpid()));
  std::filesystem::create_directories(work);
  const std::string csv = (work / "numpy.csv").string();
  // The peer's defaults: hop 367.5 (30 fps), W 736, NFFT 1024, 26 bands 0..fs/2, c0..c12.
  const std::string command = "PEERS_WORK='" + work.string() + "' /usr/bin/python3 '" + test::shared_dir() +
                              "/peers/mfcc_numpy.py' '" + wav + "' '" + csv + "' 2>/dev/null";
  if (std::system(command.c_str()) != 0) GTEST_SKIP() << "mfcc_numpy.py did not run (numpy missing?): " << command;
  const Eigen::MatrixXd peer = read_plain_csv(csv);
  std::filesystem::remove_all(work);
  ASSERT_EQ(peer.cols(), 13);

  Result<io::Audio> audio = io::read_audio(wav);
  ASSERT_TRUE(audio.ok()) << audio.message();
  MfccOptions options;
  options.sample_rate_hz = audio->sample_rate_hz;
  options.window_length_s = 736.0 / 11025.0;  // the peers' W = 2·hop + 1
  options.num_ceps = 12;
  options.include_c0 = true;
  ASSERT_EQ(peer.rows(), 1798);
  for (const double reference_rate : {0.0, 11025.0}) {  // HTK mode, the default mode
    options.reference_sample_rate_hz = reference_rate;
    Result<Eigen::MatrixXd> ours = compute_mfcc(audio->samples.data(), audio->samples.size(), options);
    ASSERT_TRUE(ours.ok()) << ours.message();
    // 60 s: our T = 1800 centred frames; the peer writes the 1798 frames that fit, its frame
    // i starting at floor(i·367.5) = our frame i + 1's first sample.
    ASSERT_EQ(ours->rows(), 1800);
    const Eigen::MatrixXd aligned = ours->middleRows(1, peer.rows());
    for (int c = 0; c < 13; ++c) {
      const double r = correlation(aligned.col(c), peer.col(c));
      EXPECT_GE(r, 0.999) << "c" << c << " reference_sample_rate_hz " << reference_rate;
      // Same arithmetic at 11025 Hz in both modes: only the peer's %.6f rounding and the
      // summation order differ.
      EXPECT_LT((aligned.col(c) - peer.col(c)).cwiseAbs().maxCoeff(), 1e-4) << "c" << c;
    }
  }
}

TEST(MfccPeer, RateInvariantAt44100And48000) {
  AVHMM_REQUIRE_SHARED(kWav);
  Result<io::Audio> low = io::read_audio(test::shared_dir() + "/" + kWav);
  ASSERT_TRUE(low.ok()) << low.message();
  MfccOptions o_low;
  o_low.include_c0 = true;
  Result<Eigen::MatrixXd> a = compute_mfcc(low->samples.data(), low->samples.size(), o_low);
  ASSERT_TRUE(a.ok()) << a.message();
  for (const double rate : {44100.0, 48000.0}) {
    Result<io::Audio> high = io::resample(*low, rate);
    ASSERT_TRUE(high.ok()) << high.message();
    // Defaults at each rate: W = 2 hops, NFFT the next power of two, 0..5512.5 Hz.
    MfccOptions o_high = o_low;
    o_high.sample_rate_hz = rate;
    Result<Eigen::MatrixXd> b = compute_mfcc(high->samples.data(), high->samples.size(), o_high);
    ASSERT_TRUE(b.ok()) << b.message();
    // Frame t is centred on t/30 s at every rate, so rows correspond one to one.
    const Eigen::Index T = std::min(a->rows(), b->rows());
    ASSERT_GE(T, 1799);
    double r_min = 1;
    for (int c = 0; c < 12; ++c) {
      const double r = correlation(a->col(c).head(T), b->col(c).head(T));
      EXPECT_GE(r, 0.99) << "c" << c << " at " << rate << " Hz";
      r_min = std::min(r_min, r);
      // Same scale, not just correlated: the means agree to a small fraction of the spread.
      const double spread = std::sqrt((a->col(c).head(T).array() - a->col(c).head(T).mean()).square().mean());
      EXPECT_LT(std::abs(a->col(c).head(T).mean() - b->col(c).head(T).mean()), 0.1 * spread)
          << "c" << c << " at " << rate << " Hz";
    }
    std::printf("[   INFO   ] %g Hz vs 11025 Hz: min r over c0..c11 = %.5f\n", rate, r_min);
  }
}

}  // namespace
}  // namespace avhmm
