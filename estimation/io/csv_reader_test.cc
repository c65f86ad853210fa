#include "estimation/io/csv_reader.h"

#include <gtest/gtest.h>

#include "estimation/io/csv_field.h"
#include "estimation/io/input_error.h"
#include "estimation/io/test_files.h"

namespace d2tsc {
namespace {

using testing::ScratchDir;
using testing::WriteFile;

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CsvReaderTest, QuotedFieldsFollowRfc4180) {
  const std::string p = WriteFile(ScratchDir(), "q.csv",
                                  "# a comment\n"
                                  "a,b,c\n"
                                  "\"N_L\", \"x, y\" ,3\n"
                                  "\"say \"\"hi\"\"\",\"two\nlines\",4\n"
                                  "plain , spaced ,5\n");
  CsvReader csv(p);
  ASSERT_EQ(csv.header().size(), 3u);
  ASSERT_TRUE(csv.Next());
  EXPECT_EQ(csv.Text(0), "N_L");
  EXPECT_EQ(csv.Text(1), "x, y");
  EXPECT_EQ(csv.Number(2), 3.0);
  EXPECT_EQ(csv.line(), 3);
  ASSERT_TRUE(csv.Next());
  EXPECT_EQ(csv.Text(0), "say \"hi\"");
  EXPECT_EQ(csv.Text(1), "two\nlines");
  EXPECT_EQ(csv.line(), 4);  // where the record starts
  ASSERT_TRUE(csv.Next());
  EXPECT_EQ(csv.Text(0), "plain");
  EXPECT_EQ(csv.Text(1), "spaced");
  EXPECT_EQ(csv.line(), 6);
  EXPECT_FALSE(csv.Next());
}

// What CsvField writes, CsvReader reads back as it was.
TEST(CsvReaderTest, CsvFieldRoundTrips) {
  const std::vector<std::string> values = {"plain",      "a, b", "say \"hi\"",
                                           "two\nlines", "",     "x,\"y\",\nz"};
  std::string text = "v,end\n";
  for (const std::string& v : values) text += CsvField(v) + ",1\n";
  EXPECT_EQ(CsvField("plain"), "plain");
  EXPECT_EQ(CsvField("a, b"), "\"a, b\"");
  CsvReader csv(WriteFile(ScratchDir(), "field.csv", text));
  for (const std::string& v : values) {
    ASSERT_TRUE(csv.Next()) << v;
    EXPECT_EQ(csv.Text(0), v);
    EXPECT_EQ(csv.Number(1), 1.0);
  }
  EXPECT_FALSE(csv.Next());
}

TEST(CsvReaderTest, ByteOrderMarkAndCrlfAreAccepted) {
  const std::string p = WriteFile(ScratchDir(), "bom.csv",
                                  "\xEF\xBB\xBFtime_s,lane\r\n5,N_L\r\n");
  CsvReader csv(p);
  csv.RequireHeader({"time_s", "lane"});
  ASSERT_TRUE(csv.Next());
  EXPECT_EQ(csv.Text(1), "N_L");
}

TEST(CsvReaderTest, UnterminatedQuoteNamesItsLine) {
  const std::string p =
      WriteFile(ScratchDir(), "u.csv", "a,b\n1,2\n\"open,3\n4,5\n");
  CsvReader csv(p);
  ASSERT_TRUE(csv.Next());
  const std::string e = ErrorOf([&] { csv.Next(); });
  EXPECT_NE(e.find("u.csv:3"), std::string::npos) << e;
  EXPECT_NE(e.find("unterminated quoted field"), std::string::npos) << e;
}

TEST(CsvReaderTest, MissingColumnNamesTheHeaderLine) {
  const std::string p =
      WriteFile(ScratchDir(), "h.csv", "# 1\n# 2\n\n# 4\n# 5\n# 6\na,b\n1,2\n");
  CsvReader csv(p);
  const std::string e = ErrorOf([&] { csv.ColumnIndex("lane"); });
  EXPECT_NE(e.find("h.csv:7"), std::string::npos) << e;
  EXPECT_NE(e.find("missing column 'lane'"), std::string::npos) << e;
}

TEST(CsvReaderTest, LongAndInvisibleValuesAreEchoedReadably) {
  const std::string big(1 << 20, '9');
  const std::string p =
      WriteFile(ScratchDir(), "big.csv", "a,b\n" + big + "x,1\n\x01z,2\n");
  CsvReader csv(p);
  ASSERT_TRUE(csv.Next());
  std::string e = ErrorOf([&] { csv.Number(0); });
  EXPECT_LT(e.size(), 400u);
  EXPECT_NE(e.find("1048577 bytes in all"), std::string::npos) << e;
  ASSERT_TRUE(csv.Next());
  e = ErrorOf([&] { csv.Number(0); });
  EXPECT_NE(e.find("\\x01z"), std::string::npos) << e;
}

}  // namespace
}  // namespace d2tsc
