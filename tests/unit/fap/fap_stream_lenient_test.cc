// The .fap reader on files written by other tools, in Xface's layout (its sample files
// Faps/joy.fap, anger.fap, beg.fap hold values beyond the recommended ranges and FAP 1/2
// entries): values out of range load unchanged with counted warnings, FAP 1 and FAP 2
// entries land in their typed fields, structure errors still fail naming file:line and the
// field, and the writer stays strict.
#include <gtest/gtest.h>

#include <initializer_list>
#include <string>
#include <vector>

#include "avhmm/fap/fap_stream.h"
#include "fap/fap_text_support.h"

namespace avhmm {
namespace {

using test::fap_mask;


// Six frames as another tool writes them. Line numbers (comments and the header count):
//   1-2 comments, 3 header, then frame k's mask on line 4 + 2k and values on 5 + 2k.
std::string xface_like_file() {
  std::string text = "# written by another tool\n# FAPs 1, 3, 53 and 48\n2.1 joy 25 6\n";
  text += fap_mask({1, 3, 53}) + "0 3 7 20 1 0 40\n";            // line 5
  text += fap_mask({1, 3, 53}) + "1 3 7 40 1 -5 41\n";           // line 7: open_jaw -5 (unidirectional)
  text += fap_mask({1, 3, 48}) + "2 10 2 63 0 1500 -20000\n";    // line 9: open_jaw 1500; FAP 48 has no range here
  text += fap_mask({2, 3}) + "3 1 70 3 20 0 1 200\n";            // line 11: expression_intensity1 70 > 63
  text += fap_mask({3, 53}) + "4 -7 900\n";                      // line 13: open_jaw -7, stretch_l_cornerlip_o 900 > 600
  text += fap_mask({3}) + "5 12.6\n";                            // line 15: a fraction, rounded
  return text;
}

const FapValueWarning* find_warning(const FapStream& stream, int id, const std::string& field, FapValueWarning::Kind kind) {
  for (const FapValueWarning& w : stream.warnings)
    if (w.fap_id == id && w.field == field && w.kind == kind) return &w;
  return nullptr;
}

TEST(FapStreamLenient, OutOfRangeValuesLoadUnchangedWithCountedWarnings) {
  Result<FapStream> stream = parse_fap_text(xface_like_file(), "joy.fap");
  ASSERT_TRUE(stream.ok()) << stream.message();
  ASSERT_EQ(stream->frames.size(), 6u);
  EXPECT_EQ(stream->name, "joy");
  // The values as written (not clamped).
  EXPECT_EQ(stream->frames[1].value[3 - 1], -5);
  EXPECT_EQ(stream->frames[2].value[3 - 1], 1500);
  EXPECT_EQ(stream->frames[2].value[48 - 1], -20000);
  EXPECT_EQ(stream->frames[4].value[3 - 1], -7);
  EXPECT_EQ(stream->frames[4].value[53 - 1], 900);
  EXPECT_EQ(stream->frames[5].value[3 - 1], 13);
  EXPECT_EQ(stream->frames[3].expression.intensity1, 70);

  using Kind = FapValueWarning::Kind;
  // open_jaw: -5 (line 7), 1500 (line 9), -7 (line 13).
  const FapValueWarning* jaw = find_warning(*stream, 3, "open_jaw", Kind::kOutOfRange);
  ASSERT_NE(jaw, nullptr);
  EXPECT_EQ(jaw->count, 3);
  EXPECT_EQ(jaw->first_at, "joy.fap:7");
  EXPECT_EQ(jaw->first_value, "-5");
  EXPECT_EQ(jaw->min_value, 0);
  EXPECT_EQ(jaw->max_value, 1080);
  EXPECT_EQ(describe_fap_warning(*jaw), "FAP 3 open_jaw: 3 values outside [0, 1080], kept (first -5 at joy.fap:7)");
  const FapValueWarning* corner = find_warning(*stream, 53, "stretch_l_cornerlip_o", Kind::kOutOfRange);
  ASSERT_NE(corner, nullptr);
  EXPECT_EQ(corner->count, 1);
  EXPECT_EQ(corner->first_at, "joy.fap:13");
  const FapValueWarning* intensity = find_warning(*stream, 2, "expression_intensity1", Kind::kOutOfRange);
  ASSERT_NE(intensity, nullptr);
  EXPECT_EQ(describe_fap_warning(*intensity), "FAP 2 expression_intensity1: 1 value outside [0, 63], kept (first 70 at joy.fap:11)");
  const FapValueWarning* rounded = find_warning(*stream, 3, "open_jaw", Kind::kRounded);
  ASSERT_NE(rounded, nullptr);
  EXPECT_EQ(describe_fap_warning(*rounded), "FAP 3 open_jaw: 1 value not an integer, rounded (first 12.6 at joy.fap:15)");
  // Nothing else: in-range values and FAP 48 (no range known to avhmm) give no warning.
  EXPECT_EQ(stream->warnings.size(), 4u);
  // Ordered by FAP id.
  EXPECT_EQ(stream->warnings.front().fap_id, 2);
  EXPECT_EQ(stream->warnings.back().fap_id, 53);
}

TEST(FapStreamLenient, VisemeAndExpressionEntriesParseIntoTheirFields) {
  Result<FapStream> stream = parse_fap_text(xface_like_file(), "joy.fap");
  ASSERT_TRUE(stream.ok()) << stream.message();
  const FapFrame& first = stream->frames[0];
  ASSERT_TRUE(first.present[0]);
  EXPECT_EQ(first.viseme.select1, 3);
  EXPECT_EQ(first.viseme.select2, 7);
  EXPECT_EQ(first.viseme.blend, 20);
  EXPECT_EQ(first.viseme.def, 1);
  EXPECT_EQ(first.value[3 - 1], 0);    // the numbers after FAP 1's four go to FAP 3 and 53
  EXPECT_EQ(first.value[53 - 1], 40);
  EXPECT_EQ(stream->frames[2].viseme, (FapViseme{10, 2, 63, 0}));
  const FapFrame& fourth = stream->frames[3];
  ASSERT_TRUE(fourth.present[1]);
  ASSERT_FALSE(fourth.present[0]);
  EXPECT_EQ(fourth.expression.select1, 1);
  EXPECT_EQ(fourth.expression.intensity1, 70);
  EXPECT_EQ(fourth.expression.select2, 3);
  EXPECT_EQ(fourth.expression.intensity2, 20);
  EXPECT_EQ(fourth.expression.init_face, 0);
  EXPECT_EQ(fourth.expression.def, 1);
  EXPECT_EQ(fourth.value[3 - 1], 200);
  EXPECT_EQ(viseme_fields()[2].name, std::string("viseme_blend"));
  EXPECT_EQ(expression_fields()[4].name, std::string("init_face"));
}

TEST(FapStreamLenient, StructureErrorsNameFileLineAndField) {
  auto error = [](const std::string& text) {
    Result<FapStream> r = parse_fap_text(text, "x.fap");
    EXPECT_FALSE(r.ok()) << text;
    return r.message();
  };
  const std::string header = "# c\n2.1 x 25 1\n";  // the first mask is on line 3, values on 4
  EXPECT_EQ(error(header + fap_mask({3}, 67) + "0 1\n"), "x.fap:3: mask of frame 0 has 67 flags, expected 68");
  // FAP 1 takes four numbers: three are a structure error, not a value warning.
  EXPECT_EQ(error(header + fap_mask({1}) + "0 3 7 20\n"),
            "x.fap:4: value line has 4 numbers, the mask on line 3 asks for 5 (frame number + values; FAP 1 takes 4, FAP 2 takes 6)");
  EXPECT_NE(error(header + fap_mask({2}) + "0 1 2 3 4 5\n").find("x.fap:4: value line has 6 numbers, the mask on line 3 asks for 7"),
            std::string::npos);
  EXPECT_EQ(error(header + fap_mask({3, 53}) + "0 10 abc\n"),
            "x.fap:4: \"abc\" is not a number (FAP 53 stretch_l_cornerlip_o, expected an integer)");
  EXPECT_EQ(error(header + fap_mask({1}) + "0 3 x 1 1\n"), "x.fap:4: \"x\" is not a number (FAP 1 viseme_select2, expected an integer)");
  EXPECT_EQ(error(header + fap_mask({3}) + "0 nan\n"), "x.fap:4: \"nan\" is not a finite number (FAP 3 open_jaw, expected an integer)");
  EXPECT_EQ(error(header + fap_mask({3}) + "0 -inf\n"), "x.fap:4: \"-inf\" is not a finite number (FAP 3 open_jaw, expected an integer)");
  EXPECT_EQ(error(header + fap_mask({3}) + "0 1e999\n"), "x.fap:4: \"1e999\" is not a finite number (FAP 3 open_jaw, expected an integer)");
  EXPECT_NE(error(header + fap_mask({3}) + "0 1e12\n").find("x.fap:4: \"1e12\" is too large (FAP 3 open_jaw"), std::string::npos);
  EXPECT_EQ(error(header + fap_mask({3}) + "0.5 1\n"), "x.fap:4: frame number \"0.5\" is not an integer");
  EXPECT_EQ(error("2.1 x 25 2\n" + fap_mask({3}) + "4 10\n" + fap_mask({3}) + "3 10\n"),
            "x.fap:5: frame number 3 does not follow 4 (frame numbers must increase)");
  EXPECT_EQ(error("2.1 x 25\n"), "x.fap:1: expected the header \"2.1 NAME FRAMERATE NFRAMES\", got \"2.1 x 25\"");
  EXPECT_EQ(error("# only\n2.1 x fast 1\n"), "x.fap:2: frame rate \"fast\" is not a positive number");
  EXPECT_EQ(error("2.1 x 25 many\n"), "x.fap:1: frame count \"many\" is not a non-negative integer");
  EXPECT_EQ(error("2.1 x 25 2\n" + fap_mask({3}) + "0 5000\n"), "x.fap: the header announces 2 frames, the file has 1");
}

TEST(FapStreamLenient, WindowsLineEndsAndAByteOrderMarkReadTheSame) {
  std::string crlf = "\xEF\xBB\xBF";
  for (char c : xface_like_file()) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  Result<FapStream> a = parse_fap_text(xface_like_file(), "joy.fap");
  Result<FapStream> b = parse_fap_text(crlf, "joy.fap");
  ASSERT_TRUE(a.ok()) << a.message();
  ASSERT_TRUE(b.ok()) << b.message();
  ASSERT_EQ(a->frames.size(), b->frames.size());
  for (size_t t = 0; t < a->frames.size(); ++t) EXPECT_EQ(a->frames[t].value, b->frames[t].value);
  ASSERT_EQ(a->warnings.size(), b->warnings.size());
  for (size_t i = 0; i < a->warnings.size(); ++i) EXPECT_EQ(describe_fap_warning(a->warnings[i]), describe_fap_warning(b->warnings[i]));
}

// Every single-token damage to a valid file either still parses or fails with a message
// that starts with the file name and names a line or the frame count.
TEST(FapStreamLenient, DamagedFilesFailNamingTheFile) {
  const std::string good = xface_like_file();
  const std::vector<std::string> replacements = {"", "x", "2", "-", "1e999", "nan", "0.5", "7 7"};
  int failures = 0, tried = 0;
  size_t start = 0;
  while (start < good.size()) {
    const size_t begin = good.find_first_not_of(" \n", start);
    if (begin == std::string::npos) break;
    const size_t end = good.find_first_of(" \n", begin);
    for (const std::string& r : replacements) {
      const std::string damaged = good.substr(0, begin) + r + good.substr(end);
      Result<FapStream> result = parse_fap_text(damaged, "d.fap");
      ++tried;
      if (result.ok()) continue;
      ++failures;
      EXPECT_EQ(result.message().rfind("d.fap:", 0), 0u) << result.message();
    }
    start = end;
  }
  EXPECT_GT(tried, 1000);
  EXPECT_GT(failures, tried / 4);  // most damage is structural: the test sees errors, not only warnings
}

TEST(FapStreamLenient, TheWriterStaysStrict) {
  // What the reader kept out of range, the writer refuses to write.
  Result<FapStream> stream = parse_fap_text(xface_like_file(), "joy.fap");
  ASSERT_TRUE(stream.ok()) << stream.message();
  Result<std::string> text = format_fap_text(*stream);
  ASSERT_FALSE(text.ok());
  EXPECT_EQ(text.message(), "fap: frame 1: FAP 3 open_jaw = -5 is outside the standard's range [0, 1080]");
  // FAP 1 and 2 fields too.
  FapStream viseme;
  viseme.frames.resize(1);
  viseme.frames[0].present[0] = true;
  viseme.frames[0].viseme = {3, 7, 64, 1};
  EXPECT_EQ(format_fap_text(viseme).message(), "fap: frame 0: FAP 1 viseme_blend = 64 is outside the standard's range [0, 63]");
  // In range: FAP 1 and 2 entries round-trip field by field, without warnings.
  viseme.frames[0].viseme = {3, 7, 63, 1};
  viseme.frames[0].present[1] = true;
  viseme.frames[0].expression = {1, 63, 6, 2, 1, 0};
  viseme.frames[0].present[3 - 1] = true;
  viseme.frames[0].value[3 - 1] = 1080;
  Result<std::string> good = format_fap_text(viseme);
  ASSERT_TRUE(good.ok()) << good.message();
  EXPECT_EQ(good->substr(good->find('\n', good->find('\n') + 1) + 1), "0 3 7 63 1 1 63 6 2 1 0 1080\n");
  Result<FapStream> back = parse_fap_text(*good, "good.fap");
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_TRUE(back->warnings.empty());
  EXPECT_EQ(back->frames[0].viseme, viseme.frames[0].viseme);
  EXPECT_EQ(back->frames[0].expression, viseme.frames[0].expression);
  EXPECT_EQ(back->frames[0].value, viseme.frames[0].value);
}

}  // namespace
}  // namespace avhmm
