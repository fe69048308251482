// Context stacking against its closed form, streaming == offline, and the errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "avhmm/frontend/context.h"

namespace avhmm {
namespace {

// a[t, c] = 100 t + c, so every stacked entry says which frame it came from.
Eigen::MatrixXd labelled(int T, int C) {
  Eigen::MatrixXd a(T, C);
  for (int t = 0; t < T; ++t)
    for (int c = 0; c < C; ++c) a(t, c) = 100.0 * t + c;
  return a;
}

TEST(Context, StacksNeighboursWithEdgeReplication) {
  const int T = 12, C = 3;
  for (int tc : {0, 2, 5}) {
    Result<Eigen::MatrixXd> o = stack_context(labelled(T, C), tc);
    ASSERT_TRUE(o.ok()) << o.message();
    ASSERT_EQ(o->rows(), T);
    ASSERT_EQ(o->cols(), C * (2 * tc + 1));
    for (int t = 0; t < T; ++t)
      for (int k = 0; k <= 2 * tc; ++k)
        for (int c = 0; c < C; ++c)
          EXPECT_EQ((*o)(t, k * C + c), 100.0 * std::clamp(t - tc + k, 0, T - 1) + c) << t << " " << k;
  }
}

TEST(Context, StreamEqualsOfflineWhateverThePopPattern) {
  const int T = 40, C = 4, tc = 5;
  const Eigen::MatrixXd a = labelled(T, C);
  const Eigen::MatrixXd offline = *stack_context(a, tc);
  std::mt19937 rng(11);
  for (int pattern = 0; pattern < 3; ++pattern) {  // pop every frame / in bursts / only at the end
    Result<ContextStream> s = ContextStream::Create(C, tc);
    ASSERT_TRUE(s.ok());
    Eigen::MatrixXd got(T, C * (2 * tc + 1));
    Eigen::VectorXd out(s->output_dim());
    int t = 0;
    auto take = [&]() {
      while (s->pop(out)) got.row(t++) = out.transpose();
    };
    for (int i = 0; i < T; ++i) {
      ASSERT_TRUE(s->push(a.row(i).transpose()).ok());
      EXPECT_EQ(s->frames_ready() + s->next_output_frame(), std::max(0, i + 1 - tc));
      if (pattern == 0 || (pattern == 1 && rng() % 4 == 0)) take();
    }
    ASSERT_TRUE(s->finish().ok());
    take();
    ASSERT_EQ(t, T);
    EXPECT_EQ(got, offline) << "pattern " << pattern;
  }
}

TEST(Context, Errors) {
  Result<Eigen::MatrixXd> short_utterance = stack_context(labelled(10, 2), 5);
  ASSERT_FALSE(short_utterance.ok());
  EXPECT_NE(short_utterance.message().find("longer than the utterance (10 frames)"), std::string::npos)
      << short_utterance.message();
  EXPECT_TRUE(stack_context(labelled(11, 2), 5).ok());
  EXPECT_NE(stack_context(Eigen::MatrixXd(0, 3), 2).message().find("empty"), std::string::npos);
  EXPECT_NE(stack_context(labelled(10, 2), -1).message().find("tc -1"), std::string::npos);
  Eigen::MatrixXd bad = labelled(10, 2);
  bad(3, 1) = std::nan("");
  EXPECT_FALSE(stack_context(bad, 1).ok());

  Result<ContextStream> s = ContextStream::Create(2, 3);
  EXPECT_NE(s->push(Eigen::VectorXd::Zero(3)).message().find("expected 2"), std::string::npos);
  EXPECT_NE(s->finish().message().find("no frames"), std::string::npos);
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(s->push(Eigen::VectorXd::Ones(2)).ok());
  EXPECT_NE(s->finish().message().find("longer than the utterance (4 frames)"), std::string::npos);
}

}  // namespace
}  // namespace avhmm
