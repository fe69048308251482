// Linear convolution of a signal with a filter by FFT (overlap-free: one transform of the
// padded whole), for the room responses and band limits of acoustic conditions.
//
//   y[n] = Σ_k h[k] · x[n − k + origin],   n = 0 … S−1   (x outside [0, S) is 0)
//
// `origin` is the filter tap that lands on the current sample: 0 for a causal response
// (a room's direct path), (H−1)/2 for a symmetric zero-phase FIR. The output has the input's
// length, so a copy stays aligned with the marks of the original.
//
// Plain double arithmetic with twiddles from std::cos/std::sin: the same binary gives the
// same bits; another libm may differ in the last bit (the copies are training data only).
#pragma once

#include <vector>

namespace avhmm {

// x [S], h [H] (H ≥ 1), 0 ≤ origin < H; returns y [S].
std::vector<float> convolve(const std::vector<float>& x, const std::vector<double>& h, int origin);

}  // namespace avhmm
