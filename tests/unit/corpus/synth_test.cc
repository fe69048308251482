// `avhmm corpus synth`: byte-identical for a seed, different digit orders for different
// seeds, and espeak-ng's phone timing lines up with the marks: the jaw opens during the
// vowel "a" of "cuatro" (the only "a" among the ten digits).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "avhmm/corpus/corpus.h"
#include "avhmm/corpus/synth_corpus.h"
#include "corpus/corpus_test_support.h"

namespace avhmm::corpus {
namespace {

SynthOptions small(std::uint64_t seed) {
  SynthOptions o;
  o.seed = seed;
  o.utterances = 3;
  return o;
}

TEST(Synth, SameSeedGivesByteIdenticalFolders) {
  // Through the CLI, one process per corpus (espeak-ng keeps state within a process).
  test::TempDir out("synth_same");
  std::string log;
  ASSERT_EQ(test::run_cli("corpus synth -o " + out / "a" + " --seed 5 --utterances 3", &log), 0) << log;
  ASSERT_EQ(test::run_cli("corpus synth -o " + out / "b" + " --seed 5 --utterances 3", &log), 0) << log;
  const auto a = test::snapshot(out / "a"), b = test::snapshot(out / "b");
  EXPECT_EQ(a.size(), 1u + 3 * 3);  // corpus.json + wav, marks, phones per utterance
  EXPECT_TRUE(a == b);
}

TEST(Synth, DifferentSeedsGiveDifferentDigitOrders) {
  test::TempDir out("synth_seeds");
  ASSERT_TRUE(synthesize_corpus(out / "a", false, small(1), nullptr).ok());
  ASSERT_TRUE(synthesize_corpus(out / "b", false, small(2), nullptr).ok());
  auto a = read_corpus_info(out / "a"), b = read_corpus_info(out / "b");
  ASSERT_TRUE(a.ok() && b.ok());
  std::set<std::string> texts;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NE(a->utterances[i].text, b->utterances[i].text);
    texts.insert(a->utterances[i].text);
    // Each text is a permutation of the ten digits.
    std::istringstream words(a->utterances[i].text);
    std::set<std::string> digits{std::istream_iterator<std::string>(words), {}};
    EXPECT_EQ(digits.size(), 10u) << a->utterances[i].text;
  }
  EXPECT_EQ(texts.size(), 3u);
}

struct Phone {
  double start, end;
  std::string name;
};

std::vector<Phone> read_lab(const std::string& path) {
  std::ifstream in(path);
  std::vector<Phone> out;
  Phone p;
  while (in >> p.start >> p.end >> p.name) out.push_back(p);
  return out;
}

TEST(Synth, JawOpensDuringTheVowelOfCuatro) {
  test::TempDir out("synth_jaw");
  ASSERT_TRUE(synthesize_corpus(out / "c", false, small(3), nullptr).ok());
  auto info = read_corpus_info(out / "c");
  ASSERT_TRUE(info.ok()) << info.message();
  const int chin = info->marks.find("chin"), nose = info->marks.find("nose_tip");
  ASSERT_GE(chin, 0);
  ASSERT_GE(nose, 0);
  for (int i = 0; i < 3; ++i) {
    auto u = read_utterance(out / "c", *info, i);
    ASSERT_TRUE(u.ok()) << u.message();
    const std::vector<Phone> phones = read_lab(out / "c/" + u->info->id + ".phones.lab");
    // "cuatro" = k w a t ** o; find its "a" (preceded by "w").
    size_t a = 0;
    for (size_t p = 1; p < phones.size(); ++p)
      if (phones[p].name == "a" && phones[p - 1].name == "w") a = p;
    ASSERT_GT(a, 0u) << "no 'a' after 'w' in " << u->info->text;
    // Jaw opening = chin below the nose tip (y down), per frame at its middle (f + 0.5) / 30.
    const auto opening = [&](int f) { return u->faces(f, info->marks.column(chin, 1)) - u->faces(f, info->marks.column(nose, 1)); };
    const auto frame_at = [&](double t) { return std::min<int>(static_cast<int>(t * 30), u->faces.rows() - 1); };
    double closed = 0;
    for (int f : u->info->neutral_frames) closed += opening(f) / u->info->neutral_frames.size();
    const int mid_a = frame_at(0.5 * (phones[a].start + phones[a].end));
    EXPECT_GT(opening(mid_a) - closed, 6.0) << "jaw opening in 'a' vs closed, mm";
    // Within "cuatro" (from its "k" to the end of its "o") the jaw is widest in the "a"
    // (± one frame): the vowel and the marks line up.
    const int from = frame_at(phones[a - 2].start), to = frame_at(phones[a + 3].end);
    int widest = from;
    for (int f = from; f <= to; ++f)
      if (opening(f) > opening(widest)) widest = f;
    EXPECT_GE(widest, frame_at(phones[a].start) - 1) << u->info->text;
    EXPECT_LE(widest, frame_at(phones[a].end) + 1) << u->info->text;
  }
}

TEST(Synth, AudioOnlyHas25BalancedVoicesAndNoMarks) {
  test::TempDir out("synth_audio");
  SynthOptions o;
  o.audio_only = true;
  o.speakers = 25;
  o.utterances = 25;
  o.digits_per_utterance = 2;
  ASSERT_TRUE(synthesize_corpus(out / "c", false, o, nullptr).ok());
  auto info = read_corpus_info(out / "c");
  ASSERT_TRUE(info.ok()) << info.message();
  EXPECT_TRUE(info->audio_only);
  std::set<std::string> voices;
  int male = 0, female = 0;
  for (const UtteranceInfo& u : info->utterances) {
    voices.insert(u.speaker);
    male += u.speaker.find("+m") != std::string::npos;
    female += u.speaker.find("+f") != std::string::npos;
    EXPECT_FALSE(std::filesystem::exists(marks_path(out / "c", u.id)));
    auto read = read_utterance(out / "c", *info, info->find_utterance(u.id));
    ASSERT_TRUE(read.ok()) << read.message();
    EXPECT_EQ(read->audio.sample_rate_hz, 11025);
  }
  EXPECT_EQ(voices.size(), 25u);
  EXPECT_EQ(male, 13);
  EXPECT_EQ(female, 12);
}

}  // namespace
}  // namespace avhmm::corpus
