// The tools' option checks: what each accepts, and a message that states the rule and quotes the
// text for everything else.

#include "fisherkit/cli/checks.hpp"
#include "fisherkit/solvers/field_table.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

namespace {

using fisherkit::cli::in_range;
using fisherkit::cli::integer_at_least;
using fisherkit::cli::non_negative_number;
using fisherkit::cli::positive_number;
using fisherkit::cli::seed_integer;
using ::testing::HasSubstr;

// What the check says of `text`: empty when it accepts it.
std::string says(const CLI::Validator& check, std::string text) {
  return check(text);
}

TEST(CliChecks, PositiveNumberAcceptsFinitePositivesOnly) {
  for (const char* ok : {"1", "1e-10", "0.5", "2.5e300"})
    EXPECT_EQ(says(positive_number(), ok), "") << ok;
  for (const char* bad : {"0", "-1", "-0", "abc", "", "1x", "nan", "inf", "1e999"})
    EXPECT_EQ(says(positive_number(), bad),
              std::string("must be a finite number > 0, not '") + bad + "'")
        << bad;
}

TEST(CliChecks, NonNegativeNumberAcceptsZero) {
  EXPECT_EQ(says(non_negative_number(), "0"), "");
  EXPECT_EQ(says(non_negative_number(), "3.5"), "");
  EXPECT_EQ(says(non_negative_number(), "-1e-300"), "must be a finite number >= 0, not '-1e-300'");
  EXPECT_EQ(says(non_negative_number(), "many"), "must be a finite number >= 0, not 'many'");
}

TEST(CliChecks, IntegerAtLeastRefusesFractionsExponentsAndTrailingText) {
  const auto check = integer_at_least(1);
  EXPECT_EQ(says(check, "1"), "");
  EXPECT_EQ(says(check, "2147483647"), "");
  for (const char* bad : {"0", "-3", "1.5", "1e3", "12abc", "", " 4", "abc"})
    EXPECT_EQ(says(check, bad), std::string("must be an integer >= 1, not '") + bad + "'") << bad;
  EXPECT_EQ(says(check, "2147483648"),
            "must be an integer >= 1 and <= 2147483647, not '2147483648'");
  EXPECT_EQ(says(integer_at_least(0), "0"), "");
  EXPECT_EQ(says(integer_at_least(-2, 2), "-2"), "");
}

TEST(CliChecks, SeedIntegerTakesEveryUnsigned64BitValueAndNoNegative) {
  for (const char* ok : {"0", "1", "18446744073709551615"}) EXPECT_EQ(says(seed_integer(), ok), "");
  for (const char* bad : {"-1", "18446744073709551616", "1.5", "1e3", "+1", "", "seed"})
    EXPECT_EQ(says(seed_integer(), bad),
              std::string("must be an integer in [0, 2^64), not '") + bad + "'")
        << bad;
}

TEST(CliChecks, InRangeStatesTheSettingsRange) {
  const auto check = in_range(fisherkit::solvers::closed_open(0, 1));
  EXPECT_EQ(says(check, "0"), "");
  EXPECT_EQ(says(check, "0.999"), "");
  EXPECT_EQ(says(check, "1"), "must be a number in [0, 1), not '1'");
  EXPECT_EQ(says(check, "x"), "must be a number in [0, 1), not 'x'");
  EXPECT_EQ(says(check, "nan"), "must be a number in [0, 1), not 'nan'");
}

TEST(CliChecks, AnOptionReportsTheRuleUnderItsName) {
  CLI::App app{"test"};
  int every = 1;
  app.add_option("--every", every)->check(integer_at_least(1));
  const char* argv[] = {"test", "--every", "0"};
  try {
    app.parse(3, argv);
    FAIL() << "--every 0 was accepted";
  } catch (const CLI::ValidationError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--every: must be an integer >= 1, not '0'"));
  }
  EXPECT_EQ(every, 1);
}

}  // namespace
