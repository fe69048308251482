// Log-domain arithmetic used by the forward-backward recursions and mixture likelihoods.
#pragma once

#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "avhmm/common/result.h"

namespace avhmm {

constexpr double kLogZero = -std::numeric_limits<double>::infinity();

// Below this, exp(x) rounds to exactly 0 in double (the smallest subnormal is e^-744.4):
// loops that skip the call there change no result (and avoid glibc's slow underflow path).
constexpr double kExpUnderflow = -746.0;

// log(exp(a) + exp(b)) without overflow; either argument may be kLogZero.
inline double log_add(double a, double b) {
  if (a < b) std::swap(a, b);
  if (b == kLogZero) return a;
  return a + std::log1p(std::exp(b - a));
}

// log Σ_i exp(x_i), stable for any finite inputs; kLogZero when every x_i is kLogZero.
// Fails on an empty vector or a NaN / +Inf entry (those signal a bug upstream).
Result<double> log_sum_exp(const Eigen::Ref<const Eigen::VectorXd>& x);

}  // namespace avhmm
