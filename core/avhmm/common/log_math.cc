#include "avhmm/common/log_math.h"

#include <string>

namespace avhmm {

Result<double> log_sum_exp(const Eigen::Ref<const Eigen::VectorXd>& x) {
  if (x.size() == 0) return Status::Error("log_sum_exp: empty input, expected at least one value");
  double max_value = kLogZero;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    if (std::isnan(x[i]) || x[i] == std::numeric_limits<double>::infinity()) {
      return Status::Error("log_sum_exp: entry " + std::to_string(i) + " is " +
                           (std::isnan(x[i]) ? "NaN" : "+Inf") + ", expected a finite log value");
    }
    max_value = std::max(max_value, x[i]);
  }
  if (max_value == kLogZero) return kLogZero;
  return max_value + std::log((x.array() - max_value).exp().sum());
}

}  // namespace avhmm
