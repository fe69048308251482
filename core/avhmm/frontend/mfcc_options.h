// Options of the audio front end: mel-frequency cepstral coefficients at the video frame
// rate (the paper's a_t, ../shared/method.md), with documented defaults and validation.
//
// The defaults give the paper's features (first 11 non-DC cepstra, 30 frames/s) with HTK's
// MFCC arithmetic (magnitude spectrum, HTK filterbank, floor 1.0 on int16-scale samples,
// orthonormal DCT-II), made independent of the input rate: the band edges are fixed in Hz
// (0..5512.5), and pre-emphasis and the spectral scale are those of 11025 Hz audio
// (reference_sample_rate_hz), so 44.1 kHz or 48 kHz microphone input gives the same
// features as the paper's 11025 Hz audio without resampling. reference_sample_rate_hz = 0
// selects plain HTK at every rate (pre-emphasis 0.97 at the input rate, no rescaling). At
// 11025 Hz both equal HTK and the numpy reference peer exactly.
#pragma once

#include <array>
#include <cstdint>
#include <limits>

#include "avhmm/common/option_fields.h"
#include "avhmm/common/result.h"

namespace avhmm {

enum class WindowType {
  kHamming,  // symmetric 0.54 - 0.46 cos(2πn/(W-1)) (HTK, the paper)
  kHann,     // symmetric 0.5 - 0.5 cos(2πn/(W-1))
};

// The window's names in the model file, flags and JS (common/option_fields.h).
inline constexpr std::array<FieldChoice<WindowType>, 2> kWindowTypeChoices{
    {{"hamming", WindowType::kHamming}, {"hann", WindowType::kHann}}};
inline constexpr const std::array<FieldChoice<WindowType>, 2>& field_choices(WindowType) { return kWindowTypeChoices; }

struct MfccOptions {
  // Rate of the input samples; any rate in [8000, 96000] Hz, as long as it is at least
  // twice high_freq_hz (or 1.4 times with accept_band_limited_input).
  double sample_rate_hz = 11025.0;
  // Frames per second = the video frame rate (30 for the paper, 25 for GRID). Frame t is
  // centred on t / frame_rate_hz seconds, so audio frame t lines up with video frame t.
  double frame_rate_hz = 30.0;
  // Analysis window in seconds; 0 means two hops (2 / frame_rate_hz, 66.7 ms at 30 fps).
  // In samples: W = round(window_length_s · sample_rate_hz).
  double window_length_s = 0.0;
  WindowType window_type = WindowType::kHamming;
  // FFT size, a power of two >= W (the FFT is radix-4/2); 0 means the smallest one (1024 for W = 735 at 11025 Hz, 4096 at
  // 44.1 kHz: both give the same 10.77 Hz bin spacing). The frame is zero-padded to it.
  int fft_length = 0;
  // The first-order pre-emphasis y[n] = x[n] − a·x[n−1] of a signal at
  // reference_sample_rate_hz (see there for how it is applied); 0 = off.
  double preemphasis = 0.97;
  // Triangular filters equally spaced on HTK's mel scale 1127 ln(1 + f/700) between the
  // band edges; FFT bins 1..fft_length/2-1 only (no DC, no Nyquist), as HTK's InitFBank.
  int num_mel_bins = 26;
  double low_freq_hz = 0.0;
  double high_freq_hz = 5512.5;  // the paper's Nyquist at 11025 Hz
  // Cepstra c1..c_num_ceps are output (the paper: 11). c0 (log-energy-like) is optional and
  // comes first when included. num_ceps + 1 <= num_mel_bins.
  int num_ceps = 11;
  bool include_c0 = false;
  // Cepstral liftering c_n *= 1 + L/2 · sin(πn/L); 0 = off (HTK uses L = 22).
  double lifter = 0.0;
  // false: filterbank on |X| (HTK's default USEPOWER=F); true: on |X|².
  bool use_power = false;
  // Filterbank energies are floored before the log (HTK's MELFLOOR), on the scale below.
  double energy_floor = 1.0;
  // Input samples are multiplied by this before anything else: 32768 turns full-scale ±1
  // floats (Web Audio, libsndfile) into the int16 scale HTK and the peers use, which is the
  // scale energy_floor and dither refer to.
  double input_scale = 32768.0;
  // Rate-independent mode (> 0), f_ref = this rate: the time-domain pre-emphasis uses
  // a_fs = a^(f_ref / fs) (the same zero in Hz; it removes the low-frequency dynamic range
  // before windowing as HTK's does), and a per-bin gain turns that filter's response into
  // the reference-rate filter's |1 − a·exp(−2πi f / f_ref)|, times f_ref / fs (the DFT of a
  // band-limited frame grows with the number of samples in it). So filterbank energies, c0
  // and the floor mean the same at any rate; at fs = f_ref the gain is 1 and the result is
  // exactly HTK's.
  // HTK mode (0): y[n] = x[n] − a·x[n−1] at the input rate whatever it is, no gain.
  // Both modes: over the whole signal, x[−1] = 0 (as HTK and ../shared/peers/mfcc_numpy.py).
  double reference_sample_rate_hz = 11025.0;
  // Gaussian dither of this standard deviation (input_scale units) added to every sample;
  // 0 = off. Deterministic: the noise of sample n depends only on dither_seed and n, so
  // streaming and offline agree exactly.
  double dither = 0.0;
  uint64_t dither_seed = 0;
  // Vocal-tract-length warp of the filterbank (linear VTLN): FFT bin k at f_k Hz is placed
  // on the mel axis at α·f_k, so α > 1 reads a shorter vocal tract's formants where this
  // one's would be. 1 = off. Training augmentation only (`train --augment-warp`): models
  // store 1 and the file format has no field for it. α < 1 reads up to high_freq_hz / α.
  double warp_factor = 1.0;
  // Input whose Nyquist frequency is below high_freq_hz. false: refused (a front end set up
  // for its own audio should cover its band). true (a model's front end applied to whatever
  // arrives, e.g. 8 kHz telephone audio; mfcc_at_rate and AudioObservationStream set it): the
  // input is read at twice its rate (rate_doubler.h; compute_mfcc and MfccStream alike), so the
  // filters above its Nyquist frequency see what a band-limited channel at the higher rate
  // leaves them (the window's leakage; at the input's own rate they would sit at the floor,
  // which cost 0.07 r on the EMA voices at 8 kHz); down to a Nyquist frequency of
  // 0.7 · high_freq_hz (5512.5 Hz: 3859 Hz, so 8 kHz input is taken), below which too little of
  // the band would be left.
  // A run-time choice: not in the model file.
  bool accept_band_limited_input = false;

  // The one definition of the fields above for every front end (common/option_fields.h):
  // the `avhmm mfcc` flags, the wasm createFrontEnd options (camelCase), the model file's
  // frontend.mfcc section and the package's TypeScript MfccOptions.
  template <class Self, class Visitor>
  static void Fields(Self& o, Visitor&& v) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    v(FieldInfo{"sample_rate_hz", "Hz", "Rate of the input samples", 8000, 96000, kNoFlag}, o.sample_rate_hz);
    v(FieldInfo{"frame_rate_hz", "Hz", "Frames per second = the video frame rate", 1, 1000, "--frame-rate"},
      o.frame_rate_hz);
    v(FieldInfo{"window_length_s", "s", "Window length in seconds; 0 = two hops", 0, 1, "--window-s"}, o.window_length_s);
    v(FieldInfo{"window_type", "", "Window shape", -kInf, kInf, "--window"}, o.window_type);
    v(FieldInfo{"fft_length", "", "FFT size; 0 = next power of two >= the window", 0, 1 << 20, "--fft-length"},
      o.fft_length);
    v(FieldInfo{"preemphasis", "", "Pre-emphasis coefficient (at 11025 Hz unless --htk)", 0, 1, "--preemphasis"},
      o.preemphasis);
    v(FieldInfo{"num_mel_bins", "", "Triangular mel filters", 2, 256, "--num-mel-bins"}, o.num_mel_bins);
    v(FieldInfo{"low_freq_hz", "Hz", "Lower band edge, Hz", 0, kInf, "--low-freq"}, o.low_freq_hz);
    v(FieldInfo{"high_freq_hz", "Hz", "Upper band edge, Hz (at most half the sample rate)", -kInf, kInf, "--high-freq"},
      o.high_freq_hz);
    v(FieldInfo{"num_ceps", "", "Cepstra c1..cN", 1, 255, "--num-ceps"}, o.num_ceps);
    v(FieldInfo{"include_c0", "", "Also output c0 (first column)", -kInf, kInf, "--c0"}, o.include_c0);
    v(FieldInfo{"lifter", "", "Cepstral lifter L; 0 = off (HTK: 22)", 0, kInf, "--lifter"}, o.lifter);
    v(FieldInfo{"use_power", "", "Filterbank on |X|^2 instead of |X|", -kInf, kInf, "--power"}, o.use_power);
    v(FieldInfo{"energy_floor", "", "Filterbank energies are floored at this before the log (> 0, int16 scale)"},
      o.energy_floor);
    v(FieldInfo{"input_scale", "", "Samples are multiplied by this first (> 0; 32768: full-scale ±1 to int16)"},
      o.input_scale);
    v(FieldInfo{"reference_sample_rate_hz", "Hz",
                "Rate-independent mode's reference rate; 0 = plain HTK at the input rate (--htk)", 0, kInf, kNoFlag},
      o.reference_sample_rate_hz);
    v(FieldInfo{"dither", "", "Gaussian dither std (int16 units); 0 = off", 0, kInf, "--dither"}, o.dither);
    v(FieldInfo{"dither_seed", "", "Dither seed", 0, kInf, "--dither-seed"}, o.dither_seed);
    // Training augmentation and a run-time choice: in no file, flag or JS option.
    v(FieldInfo{"warp_factor", "", "Vocal-tract-length warp of the filterbank (train --augment-warp)", 0.7, 1.4, kNoFlag,
                0},
      o.warp_factor);
    v(FieldInfo{"accept_band_limited_input", "", "Take input whose Nyquist frequency is below high_freq_hz",
                -kInf, kInf, kNoFlag, 0},
      o.accept_band_limited_input);
  }
};

// Checks every field; the message names the field, its value and what was expected, e.g.
// "mfcc: sample_rate_hz 8000 is below twice high_freq_hz 5512.5".
Status validate(const MfccOptions& options);

}  // namespace avhmm
