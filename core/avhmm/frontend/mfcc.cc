#include "avhmm/frontend/mfcc.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace avhmm {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.10g", v);
  return buffer;
}

double hz_to_mel(double hz) { return 1127.0 * std::log1p(hz / 700.0); }
double mel_to_hz(double mel) { return 700.0 * std::expm1(mel / 1127.0); }

// splitmix64: a counter-based generator, so dither of sample n needs no sequential state.
uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Standard normal deviate for sample `index` (Box-Muller on two 53-bit uniforms).
double dither_noise(uint64_t seed, uint64_t index) {
  const uint64_t a = splitmix64(seed ^ splitmix64(2 * index));
  const uint64_t b = splitmix64(seed ^ splitmix64(2 * index + 1));
  const double u1 = (static_cast<double>(a >> 11) + 1.0) * 0x1.0p-53;  // (0, 1]
  const double u2 = static_cast<double>(b >> 11) * 0x1.0p-53;          // [0, 1)
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

// The time-domain coefficient at the input rate: a^(f_ref/fs) puts the filter's zero at
// the same frequency in Hz as a at f_ref.
double rate_preemphasis(const MfccOptions& o) {
  if (o.reference_sample_rate_hz <= 0 || o.preemphasis <= 0) return o.preemphasis;
  return std::pow(o.preemphasis, o.reference_sample_rate_hz / o.sample_rate_hz);
}

// |1 − a·exp(−iω)|
double preemphasis_response(double a, double omega) {
  const double re = 1.0 - a * std::cos(omega), im = a * std::sin(omega);
  return std::sqrt(re * re + im * im);
}

}  // namespace

int64_t MfccFraming::first_sample(int64_t t) const {
  return static_cast<int64_t>(std::ceil(static_cast<double>(t) * hop_samples - 0.5 * window_length));
}

int64_t MfccFraming::num_frames(int64_t num_samples) const {
  if (num_samples <= 0) return 0;
  // Start from the closed form and settle rounding by the same centre test t·hop < n.
  int64_t t = static_cast<int64_t>(std::ceil(static_cast<double>(num_samples) / hop_samples));
  while (t > 0 && static_cast<double>(t - 1) * hop_samples >= static_cast<double>(num_samples)) --t;
  while (static_cast<double>(t) * hop_samples < static_cast<double>(num_samples)) ++t;
  return t;
}

Result<MfccFraming> make_framing(const MfccOptions& options) {
  AVHMM_RETURN_IF_ERROR(validate(options));
  MfccFraming framing;
  framing.hop_samples = options.sample_rate_hz / options.frame_rate_hz;
  const double window_s = options.window_length_s > 0 ? options.window_length_s : 2.0 / options.frame_rate_hz;
  framing.window_length = static_cast<int>(std::lround(window_s * options.sample_rate_hz));
  framing.fft_length = options.fft_length;
  if (framing.fft_length == 0) {
    framing.fft_length = 1;
    while (framing.fft_length < framing.window_length) framing.fft_length *= 2;
  }
  return framing;
}

SampleConditioner::SampleConditioner(const MfccOptions& options)
    : scale_(options.input_scale),
      preemphasis_(rate_preemphasis(options)),
      dither_(options.dither),
      seed_(options.dither_seed) {}

double SampleConditioner::scaled(float sample, uint64_t index) const {
  double x = scale_ * static_cast<double>(sample);
  if (dither_ > 0) x += dither_ * dither_noise(seed_, index);
  return x;
}

void SampleConditioner::process(const float* samples, size_t n, double* out) {
  for (size_t i = 0; i < n; ++i, ++index_) {
    const double x = scaled(samples[i], index_);
    out[i] = x - preemphasis_ * previous_;
    previous_ = x;
  }
}

double SampleConditioner::at(const float* x, size_t n, int64_t i) const {
  if (i < 0 || i >= static_cast<int64_t>(n)) return 0.0;
  const double previous = i > 0 ? scaled(x[i - 1], static_cast<uint64_t>(i - 1)) : 0.0;
  return scaled(x[i], static_cast<uint64_t>(i)) - preemphasis_ * previous;
}

void SampleConditioner::reset() {
  previous_ = 0.0;
  index_ = 0;
}

namespace {

Eigen::VectorXd make_window(WindowType type, int W) {
  const double a = type == WindowType::kHamming ? 0.54 : 0.5;
  Eigen::VectorXd w(W);
  for (int n = 0; n < W; ++n) w[n] = a - (1.0 - a) * std::cos(2.0 * kPi * n / (W - 1));
  return w;
}

// Per-bin gain [nfft/2 + 1] of the rate-independent mode (see MfccOptions): turns the
// response of the applied pre-emphasis a_fs into that of a at the reference rate, times
// f_ref / fs. All ones in HTK mode and at the reference rate.
Eigen::VectorXd make_bin_gain(const MfccOptions& o, int nfft) {
  const int num_bins = nfft / 2 + 1;
  const double fs = o.sample_rate_hz, ref = o.reference_sample_rate_hz;
  Eigen::VectorXd gain = Eigen::VectorXd::Ones(num_bins);
  if (ref <= 0 || fs == ref) return gain;  // exactly HTK, not 1 ± an ulp
  const double a_fs = rate_preemphasis(o);
  for (int k = 0; k < num_bins; ++k) {
    const double hz = k * fs / nfft;
    const double applied = preemphasis_response(a_fs, 2.0 * kPi * hz / fs);
    const double wanted = preemphasis_response(o.preemphasis, 2.0 * kPi * hz / ref);
    gain[k] = (ref / fs) * (applied > 0 ? wanted / applied : 1.0);
  }
  return gain;
}

// HTK InitFBank: triangles with centres equally spaced in mel, over bins 1..nfft/2-1 inside
// the band. Filter j covers bins begin[j] .. begin[j] + weights[j].size() - 1.
Status make_filterbank(const MfccOptions& o, int nfft, std::vector<int>& begin, std::vector<Eigen::VectorXd>& weights) {
  const int nf = o.num_mel_bins;
  const double fs = o.sample_rate_hz;
  const double mel_lo = hz_to_mel(o.low_freq_hz), mel_hi = hz_to_mel(o.high_freq_hz);
  std::vector<double> centre(nf + 2);
  for (int j = 0; j < nf + 2; ++j) centre[j] = mel_lo + (mel_hi - mel_lo) * j / (nf + 1.0);
  begin.assign(nf, -1);
  weights.assign(nf, Eigen::VectorXd());
  for (int j = 0; j < nf; ++j) {
    std::vector<double> w;
    for (int k = 1; k <= nfft / 2 - 1; ++k) {
      const double m = hz_to_mel(o.warp_factor * k * fs / nfft);
      if (m < mel_lo || m > mel_hi) continue;
      const double up = (m - centre[j]) / (centre[j + 1] - centre[j]);
      const double down = (centre[j + 2] - m) / (centre[j + 2] - centre[j + 1]);
      const double weight = std::max(0.0, std::min(up, down));
      if (weight <= 0) continue;
      if (begin[j] < 0) begin[j] = k;
      w.resize(k - begin[j] + 1, 0.0);  // a triangle's bins are contiguous
      w[k - begin[j]] = weight;
    }
    // Filters wholly above the Nyquist frequency (band-limited input, MfccOptions) see no
    // energy: an empty filter, floored like a silent band.
    if (begin[j] < 0 && mel_to_hz(centre[j]) >= 0.5 * fs / o.warp_factor - fs / nfft) {
      begin[j] = 0;
      continue;
    }
    if (begin[j] < 0) {
      return Status::Error("mfcc: mel filter " + std::to_string(j + 1) + " of " + std::to_string(nf) + " (" +
                           num(mel_to_hz(centre[j])) + ".." + num(mel_to_hz(centre[j + 2])) +
                           " Hz) covers no FFT bin at fft_length " + std::to_string(nfft) + " (bins " +
                           num(fs / nfft) + " Hz apart); use fewer mel bins or a larger fft_length");
    }
    weights[j] = Eigen::Map<const Eigen::VectorXd>(w.data(), static_cast<Eigen::Index>(w.size()));
  }
  return Status::Ok();
}

// Orthonormal DCT-II rows [c0?, c1..c_num_ceps] over the log energies, lifter folded in.
Eigen::MatrixXd make_dct(const MfccOptions& o) {
  const int nf = o.num_mel_bins, C = o.num_ceps + (o.include_c0 ? 1 : 0);
  Eigen::MatrixXd dct(C, nf);
  for (int r = 0; r < C; ++r) {
    const int k = o.include_c0 ? r : r + 1;
    const double lift = o.lifter > 0 ? 1.0 + 0.5 * o.lifter * std::sin(kPi * k / o.lifter) : 1.0;
    const double norm = std::sqrt(2.0 / nf) * (k == 0 ? 1.0 / std::sqrt(2.0) : 1.0);
    for (int n = 0; n < nf; ++n) dct(r, n) = lift * norm * std::cos(kPi * k * (n + 0.5) / nf);
  }
  return dct;
}

}  // namespace

Result<MfccComputer> MfccComputer::Create(const MfccOptions& options) {
  Result<MfccFraming> framing = make_framing(options);
  if (!framing.ok()) return framing.status();
  MfccComputer c;
  c.options_ = options;
  c.framing_ = *framing;
  const int nfft = c.framing_.fft_length;
  c.window_ = make_window(options.window_type, c.framing_.window_length);
  c.bin_gain_ = make_bin_gain(options, nfft);
  AVHMM_RETURN_IF_ERROR(make_filterbank(options, nfft, c.filter_begin_, c.filter_weights_));
  c.dct_ = make_dct(options);
  c.fft_ = RealFft(nfft);
  c.fft_in_.assign(nfft, 0.0);
  c.magnitude_.setZero(nfft / 2 + 1);
  for (size_t j = 0; j < c.filter_weights_.size(); ++j)
    c.used_bins_ = std::max(c.used_bins_, c.filter_begin_[j] + static_cast<int>(c.filter_weights_[j].size()));
  c.log_energy_.setZero(options.num_mel_bins);
  return c;
}

void MfccComputer::compute(const double* frame, double* out) {
  const int W = framing_.window_length;
  for (int n = 0; n < W; ++n) fft_in_[n] = frame[n] * window_[n];  // the tail stays zero
  // Only the bins below the top filter's edge (at 48 kHz with filters to 5.5 kHz, a quarter).
  fft_.magnitudes(fft_in_.data(), magnitude_.data(), used_bins_);
  auto used = magnitude_.head(used_bins_).array();
  used *= bin_gain_.head(used_bins_).array();
  if (options_.use_power) used *= used;
  for (size_t j = 0; j < filter_weights_.size(); ++j) {
    const Eigen::VectorXd& w = filter_weights_[j];
    const double e = w.dot(magnitude_.segment(filter_begin_[j], w.size()));
    log_energy_[static_cast<Eigen::Index>(j)] = std::log(std::max(e, options_.energy_floor));
  }
  Eigen::Map<Eigen::VectorXd>(out, dct_.rows()).noalias() = dct_ * log_energy_;
}

bool reads_doubled_rate(const MfccOptions& options) {
  return options.accept_band_limited_input && options.sample_rate_hz < 2.0 * options.high_freq_hz;
}

Result<Eigen::MatrixXd> compute_mfcc(const float* samples, size_t n, const MfccOptions& options) {
  Result<MfccComputer> computer = MfccComputer::Create(options);
  if (!computer.ok()) return computer.status();
  if (n == 0 || samples == nullptr) return Status::Error("mfcc: empty signal (0 samples), expected at least one sample");
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(samples[i]))
      return Status::Error("mfcc: sample " + std::to_string(i) + " is " + (std::isnan(samples[i]) ? "NaN" : "Inf") +
                           ", expected finite samples");
  }
  if (reads_doubled_rate(options)) {
    Result<std::vector<float>> doubled = double_rate(samples, n);
    if (!doubled.ok()) return doubled.status();
    MfccOptions at_double = options;
    at_double.sample_rate_hz *= 2;
    return compute_mfcc(doubled->data(), doubled->size(), at_double);
  }
  const SampleConditioner conditioner(options);
  const MfccFraming& framing = computer->framing();
  const int W = framing.window_length, C = computer->num_coefficients();
  const int64_t T = framing.num_frames(static_cast<int64_t>(n));
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> out(T, C);
  std::vector<double> frame(W);
  for (int64_t t = 0; t < T; ++t) {
    const int64_t s = framing.first_sample(t);
    for (int i = 0; i < W; ++i) frame[i] = conditioner.at(samples, n, s + i);
    computer->compute(frame.data(), out.row(t).data());
  }
  return Eigen::MatrixXd(out);
}

}  // namespace avhmm
