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
  for (ContextWindow w : {ContextWindow{0, 0}, ContextWindow{2, 2}, ContextWindow{5, 5}, ContextWindow{5, 1},
                          ContextWindow{3, 0}, ContextWindow{0, 4}}) {
    Result<Eigen::MatrixXd> o = stack_context(labelled(T, C), w);
    ASSERT_TRUE(o.ok()) << o.message();
    ASSERT_EQ(o->rows(), T);
    ASSERT_EQ(o->cols(), C * (w.past + w.future + 1));
    for (int t = 0; t < T; ++t)
      for (int k = 0; k <= w.past + w.future; ++k)
        for (int c = 0; c < C; ++c)
          EXPECT_EQ((*o)(t, k * C + c), 100.0 * std::clamp(t - w.past + k, 0, T - 1) + c)
              << context_name(w) << " " << t << " " << k;
  }
  // The symmetric overload is P = F = tc.
  EXPECT_EQ(*stack_context(labelled(T, C), 2), *stack_context(labelled(T, C), ContextWindow{2, 2}));
}

TEST(Context, NamesAndParses) {
  EXPECT_EQ(context_name({3, 3}), "3");
  EXPECT_EQ(context_name({5, 1}), "5:1");
  EXPECT_EQ(*parse_context("3"), (ContextWindow{3, 3}));
  EXPECT_EQ(*parse_context("5:1"), (ContextWindow{5, 1}));
  EXPECT_EQ(*parse_context("0:0"), (ContextWindow{0, 0}));
  for (const char* bad : {"", "-1", "3:", ":2", "3.5", "a", "1:2:3", " 3", "101", "4:101"}) {
    Result<ContextWindow> c = parse_context(bad);
    ASSERT_FALSE(c.ok()) << bad;
    EXPECT_NE(c.message().find("expected"), std::string::npos) << c.message();
  }
  EXPECT_NE(parse_context("x").message().find("'x'"), std::string::npos);
}

TEST(Context, StreamEqualsOfflineWhateverThePopPattern) {
  const int T = 40, C = 4;
  const Eigen::MatrixXd a = labelled(T, C);
  std::mt19937 rng(11);
  for (ContextWindow w : {ContextWindow{5, 5}, ContextWindow{5, 1}, ContextWindow{1, 4}, ContextWindow{6, 0}})
  for (int pattern = 0; pattern < 3; ++pattern) {  // pop every frame / in bursts / only at the end
    const Eigen::MatrixXd offline = *stack_context(a, w);
    const int tc = w.future;  // look-ahead: frame t is out once t + F is in
    Result<ContextStream> s = ContextStream::Create(C, w);
    ASSERT_TRUE(s.ok());
    EXPECT_EQ(s->lookahead_frames(), w.future);
    Eigen::MatrixXd got(T, C * w.width());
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
    EXPECT_EQ(got, offline) << context_name(w) << " pattern " << pattern;
  }
}

TEST(Context, Errors) {
  Result<Eigen::MatrixXd> short_utterance = stack_context(labelled(10, 2), 5);
  ASSERT_FALSE(short_utterance.ok());
  EXPECT_NE(short_utterance.message().find("longer than the utterance (10 frames)"), std::string::npos)
      << short_utterance.message();
  EXPECT_TRUE(stack_context(labelled(11, 2), 5).ok());
  EXPECT_NE(stack_context(Eigen::MatrixXd(0, 3), 2).message().find("empty"), std::string::npos);
  EXPECT_NE(stack_context(labelled(10, 2), -1).message().find("-1 past"), std::string::npos);
  EXPECT_NE(stack_context(labelled(10, 2), ContextWindow{2, 101}).message().find("101 future"), std::string::npos);
  EXPECT_FALSE(stack_context(labelled(10, 2), ContextWindow{6, 4}).ok());  // 11 frames > 10
  EXPECT_TRUE(stack_context(labelled(10, 2), ContextWindow{6, 3}).ok());
  Eigen::MatrixXd bad = labelled(10, 2);
  bad(3, 1) = std::nan("");
  EXPECT_FALSE(stack_context(bad, 1).ok());

  EXPECT_FALSE(ContextStream::Create(2, ContextWindow{0, -1}).ok());
  Result<ContextStream> s = ContextStream::Create(2, ContextWindow{3, 3});
  EXPECT_NE(s->push(Eigen::VectorXd::Zero(3)).message().find("expected 2"), std::string::npos);
  EXPECT_NE(s->finish().message().find("no frames"), std::string::npos);
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(s->push(Eigen::VectorXd::Ones(2)).ok());
  EXPECT_NE(s->finish().message().find("longer than the utterance (4 frames)"), std::string::npos);
}

}  // namespace
}  // namespace avhmm
