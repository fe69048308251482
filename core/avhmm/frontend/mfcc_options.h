// Options of the audio front end: mel-frequency cepstral coefficients at the video frame
// rate (the paper's a_t, ../shared/method.md), with documented defaults and validation.
//
// The defaults reproduce the paper's features (first 11 non-DC cepstra of 11025 Hz audio,
// 30 frames/s) and HTK's MFCC arithmetic (magnitude spectrum, HTK filterbank, floor 1.0 on
// int16-scale samples, orthonormal DCT-II). The band edges are fixed in Hz (0..5512.5) and
// magnitudes are rescaled to the reference rate, so 44.1 kHz or 48 kHz microphone input
// gives (nearly) the same features as 11025 Hz audio without resampling.
#pragma once

#include <cstdint>

#include "avhmm/common/result.h"

namespace avhmm {

enum class WindowType {
  kHamming,  // symmetric 0.54 - 0.46 cos(2πn/(W-1)) (HTK, the paper)
  kHann,     // symmetric 0.5 - 0.5 cos(2πn/(W-1))
};

struct MfccOptions {
  // Rate of the input samples; any rate in [8000, 96000] Hz, as long as it is at least
  // twice high_freq_hz.
  double sample_rate_hz = 11025.0;
  // Frames per second = the video frame rate (30 for the paper, 25 for GRID). Frame t is
  // centred on t / frame_rate_hz seconds, so audio frame t lines up with video frame t.
  double frame_rate_hz = 30.0;
  // Analysis window in seconds; 0 means two hops (2 / frame_rate_hz, 66.7 ms at 30 fps).
  // In samples: W = round(window_length_s · sample_rate_hz).
  double window_length_s = 0.0;
  WindowType window_type = WindowType::kHamming;
  // FFT size; 0 means the smallest power of two >= W (1024 for W = 735 at 11025 Hz, 4096 at
  // 44.1 kHz: both give the same 10.77 Hz bin spacing). The frame is zero-padded to it.
  int fft_length = 0;
  // y[n] = x[n] - preemphasis · x[n-1], applied over the whole signal (x[-1] = 0); 0 = off.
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
  // Spectral magnitudes are multiplied by reference_sample_rate_hz / sample_rate_hz: the DFT
  // of a band-limited frame grows with the number of samples in it, so this keeps
  // filterbank energies (hence c0 and the floor) the same at any rate. 1 at 11025 Hz, i.e.
  // HTK's values. 0 = no rescaling.
  double reference_sample_rate_hz = 11025.0;
  // Gaussian dither of this standard deviation (input_scale units) added to every sample;
  // 0 = off. Deterministic: the noise of sample n depends only on dither_seed and n, so
  // streaming and offline agree exactly.
  double dither = 0.0;
  uint64_t dither_seed = 0;
};

// Checks every field; the message names the field, its value and what was expected, e.g.
// "mfcc: sample_rate_hz 8000 is below twice high_freq_hz 5512.5".
Status validate(const MfccOptions& options);

}  // namespace avhmm
