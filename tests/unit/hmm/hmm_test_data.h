// Shared by the HMM tests: sequences from a known 3-state source, and Baum-Welch options
// with every floor off, so that EM's closed forms hold exactly.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/random.h"
#include "avhmm/hmm/baum_welch.h"

namespace avhmm::test {

// Sequences from a 3-state left-to-right-ish source with well-separated Gaussian states.
inline std::vector<Eigen::MatrixXd> synthetic_sequences(int count, int length, int D, std::uint64_t seed) {
  Random rng(seed);
  std::vector<Eigen::MatrixXd> out;
  for (int s = 0; s < count; ++s) {
    Eigen::MatrixXd X(length, D);
    int state = 0;
    for (int t = 0; t < length; ++t) {
      if (rng.uniform() < 0.1) state = (state + 1) % 3;
      for (int d = 0; d < D; ++d) X(t, d) = 3.0 * ((state + d) % 3) + (1.0 + 0.3 * d) * rng.normal();
      X(t, 0) += 0.5 * X(t, D - 1);  // correlated dimensions, for the full covariances
    }
    out.push_back(X);
  }
  return out;
}

inline BaumWelchOptions exact_em_options(int iterations) {
  BaumWelchOptions o;
  o.max_iterations = iterations;
  o.tolerance = 0;
  o.variance_floor = 0;
  o.min_variance = 1e-10;
  o.ridge = 0;
  o.weight_floor = 0;
  o.min_mixture_occupancy = 0;
  return o;
}

}  // namespace avhmm::test
