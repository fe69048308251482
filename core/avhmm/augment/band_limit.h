// Band limits for acoustic conditions: the telephone channel's 300-3400 Hz and the like, as
// a linear-phase windowed-sinc FIR applied with zero delay (the copy stays aligned with the
// marks of the original; it is for training copies and test mixtures, not for streaming).
//
//   h[k] = w[k] · (2 f_hi/fs · sinc(2 f_hi k/fs) − 2 f_lo/fs · sinc(2 f_lo k/fs)),
//   k = −L … L,  L = round(0.016 fs),  w the Blackman window (stop band below −74 dB,
//   transition ≈ 5.5 fs / (2L + 1): 170 Hz at 16 kHz).
// f_lo = 0 gives a low-pass; f_hi ≥ fs/2 a high-pass.
#pragma once

#include <vector>

#include "avhmm/common/result.h"

namespace avhmm {

// x [S] at sample_rate_hz through the band [low_hz, high_hz]; y [S]. Fails unless
// 0 ≤ low_hz < high_hz and low_hz < sample_rate_hz / 2.
Result<std::vector<float>> band_limit(const std::vector<float>& x, double sample_rate_hz, double low_hz, double high_hz);

}  // namespace avhmm
