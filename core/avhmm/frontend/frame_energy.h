// The level meter: log RMS energy of the signal around each video frame time. It is the
// baseline every mouth model must beat (a mouth that opens with loudness), reported beside
// the lip-opening scores of `avhmm eval --opening`.
//
//   e_t = ½ ln( 1/W Σ_{n ∈ window_t} x_n² + 1e-10 ),  window_t = W samples centred at t / frame_rate
//
// W = round(window_s · sample_rate); samples outside the signal count as 0.
#pragma once

#include <cstddef>

#include <Eigen/Core>

namespace avhmm {

// [frames] log RMS energies at t = n / frame_rate_hz, n = 0 .. frames − 1.
Eigen::VectorXd frame_log_energy(const float* samples, size_t count, double sample_rate_hz, double frame_rate_hz,
                                 int frames, double window_s = 0.025);

}  // namespace avhmm
