#include "fisherkit/analysis/csv.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "fisherkit/analysis/errors.hpp"
#include "fisherkit/test_support/scratch_folder.hpp"

namespace fa = fisherkit::analysis;
using fisherkit::test_support::ScratchFolder;
using fisherkit::test_support::write_file;
using ::testing::HasSubstr;

namespace {

// The message of the InputError that reading `content` with `required` raises.
std::string read_error(const ScratchFolder& dir, const std::string& content,
                       const std::vector<std::string>& required = {}) {
  write_file(dir / "t.csv", content);
  try {
    fa::CsvTable::read(dir / "t.csv", required);
  } catch (const fa::InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for:\n" << content;
  return {};
}

}  // namespace

TEST(CsvTable, ReadsColumnsByHeaderNameTrimmingSpacesAndCarriageReturns) {
  ScratchFolder dir;
  write_file(dir / "t.csv", "a, b ,c\r\n1, 2.5 ,x\r\n\n-3e-2,+4,y\r\n");
  const auto t = fa::CsvTable::read(dir / "t.csv", {"a", "c"});
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.header(), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_DOUBLE_EQ(t.number(0, t.column("b")), 2.5);
  EXPECT_DOUBLE_EQ(t.number(1, t.column("a")), -0.03);
  EXPECT_DOUBLE_EQ(t.number(1, t.column("b")), 4.0);
  EXPECT_EQ(t.text(1, t.column("c")), "y");
  EXPECT_EQ(t.line(1), 4u);  // the blank line still counts
  EXPECT_EQ(t.numbers("a"), (std::vector<double>{1.0, -0.03}));
}

TEST(CsvTable, AcceptsNanAndInfAndWholeNumbersAsIntegers) {
  ScratchFolder dir;
  write_file(dir / "t.csv", "v,n\nnan,12\ninf,12.0\n");
  const auto t = fa::CsvTable::read(dir / "t.csv", {});
  EXPECT_TRUE(std::isnan(t.number(0, 0)));
  EXPECT_TRUE(std::isinf(t.number(1, 0)));
  EXPECT_EQ(t.integer(0, 1), 12);
  EXPECT_EQ(t.integer(1, 1), 12);
}

TEST(CsvTable, NamesFileLineAndColumnOfAValueThatIsNotANumber) {
  ScratchFolder dir;
  write_file(dir / "t.csv", "a,b\n1,2\n3,abc\n4,1.5x\n5,\n6,1.5\n");
  const auto t = fa::CsvTable::read(dir / "t.csv", {});
  const auto message = [&](auto&& call) {
    try {
      call();
    } catch (const fa::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(message([&] { t.number(1, 1); }),
              HasSubstr("t.csv:3: column 'b': 'abc' is not a number"));
  EXPECT_THAT(message([&] { t.number(2, 1); }), HasSubstr("t.csv:4: column 'b': '1.5x'"));
  EXPECT_THAT(message([&] { t.number(3, 1); }), HasSubstr("t.csv:5: column 'b': empty field"));
  EXPECT_THAT(message([&] { t.integer(4, 1); }),
              HasSubstr("t.csv:6: column 'b': '1.5' is not an integer"));
}

TEST(CsvTable, RejectsMalformedFilesNamingFileAndLine) {
  ScratchFolder dir;
  EXPECT_THAT(read_error(dir, "a,b\n1,2\n3\n"),
              HasSubstr("t.csv:3: expected 2 fields as in the header, found 1"));
  EXPECT_THAT(read_error(dir, "a,b\n1,2,3\n"), HasSubstr("t.csv:2: expected 2 fields"));
  EXPECT_THAT(read_error(dir, ""), HasSubstr("t.csv: empty file (no header line)"));
  EXPECT_THAT(read_error(dir, "\n\n"), HasSubstr("empty file"));
  EXPECT_THAT(read_error(dir, "a,b\n"), HasSubstr("t.csv: no data rows"));
  EXPECT_THAT(read_error(dir, "a,a\n1,2\n"), HasSubstr("t.csv:1: duplicate header column 'a'"));
  EXPECT_THAT(read_error(dir, "a,,b\n1,2,3\n"), HasSubstr("header column 2 has no name"));
  EXPECT_THAT(read_error(dir, "a,b\n\"1\",2\n"), HasSubstr("t.csv:2: quoted fields"));
  EXPECT_THAT(read_error(dir, "a,b\n1,2\n", {"a", "seconds"}),
              HasSubstr("t.csv: missing column 'seconds' (header: a,b)"));
}

TEST(CsvTable, AMissingFileIsAnInputErrorNamingIt) {
  ScratchFolder dir;
  try {
    fa::CsvTable::read(dir / "absent.csv", {});
    FAIL() << "no error";
  } catch (const fa::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("absent.csv: no such file"));
  }
}
