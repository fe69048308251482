#include "avhmm/common/log_math.h"

#include <gtest/gtest.h>

#include <cmath>

namespace avhmm {
namespace {

TEST(LogSumExp, MatchesDirectSumOnModerateValues) {
  Eigen::VectorXd x(4);
  x << -1.0, 0.5, 2.0, -3.25;
  const double expected = std::log(std::exp(-1.0) + std::exp(0.5) + std::exp(2.0) + std::exp(-3.25));
  auto result = log_sum_exp(x);
  ASSERT_TRUE(result.ok()) << result.message();
  EXPECT_NEAR(*result, expected, 1e-14);
}

TEST(LogSumExp, StaysFiniteWhereExpOverflows) {
  Eigen::VectorXd x(2);
  x << 1000.0, 1000.0;  // exp(1000) overflows a double; log(2 e^1000) = 1000 + log 2.
  auto result = log_sum_exp(x);
  ASSERT_TRUE(result.ok());
  EXPECT_NEAR(*result, 1000.0 + std::log(2.0), 1e-12);
}

TEST(LogSumExp, AllLogZeroGivesLogZero) {
  Eigen::VectorXd x = Eigen::VectorXd::Constant(3, kLogZero);
  auto result = log_sum_exp(x);
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(*result, kLogZero);
}

TEST(LogSumExp, RejectsEmptyAndNaNWithAMessage) {
  auto empty = log_sum_exp(Eigen::VectorXd());
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.message().find("empty"), std::string::npos);

  Eigen::VectorXd x(2);
  x << 0.0, std::nan("");
  auto nan = log_sum_exp(x);
  ASSERT_FALSE(nan.ok());
  EXPECT_NE(nan.message().find("entry 1 is NaN"), std::string::npos) << nan.message();
}

TEST(LogAdd, AgreesWithLogSumExpOfTwo) {
  Eigen::VectorXd x(2);
  x << -7.5, -2.0;
  EXPECT_NEAR(log_add(-7.5, -2.0), *log_sum_exp(x), 1e-15);
  EXPECT_EQ(log_add(kLogZero, -2.0), -2.0);
}

}  // namespace
}  // namespace avhmm
