#include "avhmm/io/csv_table.h"

#include <gtest/gtest.h>

#include <cmath>

namespace avhmm::io {
namespace {

TEST(CsvTable, RoundTripsValuesAndMissingCells) {
  CsvTable table;
  table.header = {"t_s", "v1"};
  table.values.resize(2, 2);
  table.values << 0.0, 1.0f / 3.0f, 1.0 / 30.0, std::nan("");
  auto parsed = parse_csv(format_csv(table), "mem");
  ASSERT_TRUE(parsed.ok()) << parsed.message();
  EXPECT_EQ(parsed->header, table.header);
  // %.9g is enough digits for a float32 value to come back bit-exactly.
  EXPECT_EQ(static_cast<float>(parsed->values(0, 1)), 1.0f / 3.0f);
  EXPECT_NEAR(parsed->values(1, 0), 1.0 / 30.0, 1e-10);
  EXPECT_TRUE(std::isnan(parsed->values(1, 1)));
}

TEST(CsvTable, NamesLineAndColumnOfBadCells) {
  auto wrong_count = parse_csv("a,b\n1,2\n3\n", "marks.csv");
  ASSERT_FALSE(wrong_count.ok());
  EXPECT_EQ(wrong_count.message(), "marks.csv:3: 1 columns, expected 2 as in the header");
  auto not_a_number = parse_csv("a,b\n1,x2\n", "marks.csv");
  ASSERT_FALSE(not_a_number.ok());
  EXPECT_EQ(not_a_number.message(), "marks.csv:2: column 2 (b) is 'x2', expected a finite number or empty");
  EXPECT_FALSE(parse_csv("", "empty.csv").ok());
}

}  // namespace
}  // namespace avhmm::io
