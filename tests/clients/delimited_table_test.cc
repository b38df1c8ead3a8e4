// The fast delimited-text parser: delimiter sniffing, CRLF, quoted header
// names, column selection, row limits, trailing blank lines, and exact
// (correctly rounded) numbers compared with strtod.
#include "clients/io/delimited_table.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cmath>
#include <random>

#include "clients/io/input_error.h"

namespace balance::clients {
namespace {

TEST(DelimitedTableTest, SniffsTheMostFrequentDelimiter) {
  EXPECT_EQ(SniffDelimiter("a\tb\tc"), '\t');
  EXPECT_EQ(SniffDelimiter("a,b;c,d"), ',');
  EXPECT_EQ(SniffDelimiter("a;b;c"), ';');
  EXPECT_EQ(SniffDelimiter("a b   c"), ' ');
}

TEST(DelimitedTableTest, CrlfQuotedHeaderSelectionAndTrailingBlankLines) {
  const std::string text = "\"t (s)\",\"x (m)\",\"y (m)\"\r\n0,1.5,-2\r\n1,2.5,-3\r\n\r\n\n";
  const TableHeader header = ReadTableHeader(text, 0, "f");
  EXPECT_EQ(header.names, (std::vector<std::string>{"t (s)", "x (m)", "y (m)"}));
  EXPECT_EQ(header.data_line, 2u);
  std::vector<double> out;
  EXPECT_EQ(ParseTableRows(text, header, {2, 0}, 0, "f", &out), 2u);
  EXPECT_EQ(out, (std::vector<double>{-2, 0, -3, 1}));
  out.clear();
  EXPECT_EQ(ParseTableRows(text, header, {1}, 1, "f", &out), 1u);
  EXPECT_EQ(out, (std::vector<double>{1.5}));
}

TEST(DelimitedTableTest, ANumericFirstLineIsData) {
  const std::string text = "1 2\n3 4\n";
  const TableHeader header = ReadTableHeader(text, 0, "f");
  EXPECT_EQ(header.names, (std::vector<std::string>{"column1", "column2"}));
  EXPECT_EQ(header.data_line, 1u);
  std::vector<double> out;
  EXPECT_EQ(ParseTableRows(text, header, {1, 0}, 0, "f", &out), 2u);
  EXPECT_EQ(out, (std::vector<double>{2, 1, 4, 3}));
}

TEST(DelimitedTableTest, DataAfterABlankLineIsAnError) {
  const std::string text = "a,b\n1,2\n\n3,4\n";
  const TableHeader header = ReadTableHeader(text, 0, "f");
  std::vector<double> out;
  try {
    ParseTableRows(text, header, {0, 1}, 0, "f", &out);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "f: line 3: blank line inside the data");
  }
}

TEST(DelimitedTableTest, RandomNumbersRoundLikeStrtod) {
  // 17 significant digits, subnormal-free exponents from 1e-300 to 1e300:
  // std::from_chars and strtod both round correctly, so they agree exactly.
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> mantissa(-10.0, 10.0);
  std::uniform_int_distribution<int> exponent(-300, 300);
  std::string text = "a\tb\n";
  std::vector<std::string> fields;
  for (int i = 0; i < 2000; ++i) {
    char buffer[2][40];
    for (auto& b : buffer) {
      std::snprintf(b, sizeof(b), "%.17g", mantissa(rng) * std::pow(10.0, exponent(rng)));
      fields.push_back(b);
    }
    text += std::string(buffer[0]) + "\t" + buffer[1] + "\n";
  }
  const TableHeader header = ReadTableHeader(text, 0, "f");
  std::vector<double> out;
  ASSERT_EQ(ParseTableRows(text, header, {0, 1}, 0, "f", &out), 2000u);
  for (size_t i = 0; i < fields.size(); ++i) {
    ASSERT_EQ(out[i], std::strtod(fields[i].c_str(), nullptr)) << fields[i];
  }
}

}  // namespace
}  // namespace balance::clients
