// Settings defined once: a struct's field table drives range checks, JSON in both directions,
// `key=value` overrides and the help text.
#include "fisherkit/solvers/field_table.hpp"
#include "fisherkit/solvers/field_table_json.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace fisherkit::solvers {

enum class Colour { red, green };
template <>
struct EnumNames<Colour> {
  static constexpr std::pair<Colour, std::string_view> values[] = {{Colour::red, "red"},
                                                                   {Colour::green, "green"}};
};

namespace {

using ::testing::HasSubstr;

struct Example {
  double rate = 0.5;
  int count = 3;
  std::uint64_t seed = 7;
  bool flag = false;
  std::string name = "x";
  Colour colour = Colour::green;
  std::vector<int> widths{64, 64};
  std::vector<double> tolerances{1e-2, 1e-4};
  std::optional<int> cap;

  static constexpr auto fields() {
    return std::tuple{field("rate", &Example::rate, open(0, 1), "a rate"),
                      field("count", &Example::count, at_least(1), "a count"),
                      field("seed", &Example::seed, "a seed"),
                      field("flag", &Example::flag, "a flag"),
                      field("name", &Example::name, "a name"),
                      field("colour", &Example::colour, "a colour"),
                      field("widths", &Example::widths, at_least(1), "widths"),
                      field("tolerances", &Example::tolerances, open(0, 1), "tolerances"),
                      field("cap", &Example::cap, at_least(1), "an optional cap")};
  }
};

TEST(FieldTable, RangeErrorsNameEachFieldOutOfItsRange) {
  EXPECT_TRUE(range_errors(Example{}).empty());
  Example e;
  e.rate = 1;
  e.count = 0;
  e.widths = {64, 0};
  e.tolerances = {0.1, 2};
  e.cap = 0;
  const auto errors = range_errors(e, "p_");
  ASSERT_EQ(errors.size(), 5u);
  EXPECT_EQ(errors[0], "p_rate must be in (0, 1)");
  EXPECT_EQ(errors[1], "p_count must be >= 1");
  EXPECT_EQ(errors[2], "p_widths entries must be >= 1");
  EXPECT_EQ(errors[3], "p_tolerances entries must be in (0, 1)");
  EXPECT_EQ(errors[4], "p_cap must be >= 1");
  e = {};
  e.rate = std::nan("");
  EXPECT_EQ(range_errors(e).size(), 1u);
}

TEST(FieldTable, JsonRoundTripsEveryFieldInTableOrder) {
  Example e;
  e.rate = 0.25;
  e.colour = Colour::red;
  e.cap = 9;
  nlohmann::ordered_json j;
  fields_to_json(e, j);
  EXPECT_EQ(j.dump(), R"({"rate":0.25,"count":3,"seed":7,"flag":false,"name":"x","colour":"red",)"
                      R"("widths":[64,64],"tolerances":[0.01,0.0001],"cap":9})");
  Example back;
  fields_from_json(nlohmann::json::parse(j.dump()), back);
  EXPECT_EQ(back.rate, 0.25);
  EXPECT_EQ(back.colour, Colour::red);
  EXPECT_EQ(back.cap, 9);
  EXPECT_EQ(back.widths, e.widths);
}

TEST(FieldTable, ReadingRefusesMissingFieldsWrongTypesAndUnknownEnumValues) {
  nlohmann::json j;
  fields_to_json(Example{}, j);
  Example e;
  auto refused = [&](nlohmann::json bad, const char* message) {
    try {
      fields_from_json(bad, e);
      ADD_FAILURE() << "accepted " << bad.dump();
    } catch (const std::invalid_argument& ex) {
      EXPECT_THAT(ex.what(), HasSubstr(message));
    }
  };
  nlohmann::json missing = j;
  missing.erase("count");
  refused(missing, "missing field 'count'");
  nlohmann::json wrong = j;
  wrong["count"] = "three";
  refused(wrong, "field 'count': wrong type");
  nlohmann::json colour = j;
  colour["colour"] = "blue";
  refused(colour, "unknown value 'blue' (known: red, green)");
  for (const nlohmann::json& bad : {nlohmann::json(1.5), nlohmann::json(1e300),
                                    nlohmann::json(4294967296LL), nlohmann::json(true)}) {
    nlohmann::json number = j;
    number["count"] = bad;  // never converted unchecked (undefined behaviour in nlohmann)
    refused(number, "field 'count': wrong type");
  }
  nlohmann::json negative_seed = j;
  negative_seed["seed"] = -1;
  refused(negative_seed, "field 'seed': wrong type");
  EXPECT_TRUE(has_field<Example>("rate"));
  EXPECT_FALSE(has_field<Example>("speed"));
}

TEST(FieldTable, AssignmentsParseEachTypeAndRefuseMalformedText) {
  Example e;
  EXPECT_TRUE(assign_field(e, "rate", "0.125"));
  EXPECT_TRUE(assign_field(e, "count", "12"));
  EXPECT_TRUE(assign_field(e, "flag", "yes"));
  EXPECT_TRUE(assign_field(e, "colour", "red"));
  EXPECT_TRUE(assign_field(e, "widths", "[256,128]"));
  EXPECT_TRUE(assign_field(e, "tolerances", "1e-1,1e-2,1e-4"));
  EXPECT_TRUE(assign_field(e, "cap", "5"));
  EXPECT_EQ(e.rate, 0.125);
  EXPECT_EQ(e.count, 12);
  EXPECT_TRUE(e.flag);
  EXPECT_EQ(e.colour, Colour::red);
  EXPECT_EQ(e.widths, (std::vector<int>{256, 128}));
  EXPECT_EQ(e.tolerances, (std::vector<double>{1e-1, 1e-2, 1e-4}));
  EXPECT_EQ(e.cap, 5);
  EXPECT_TRUE(assign_field(e, "cap", "none"));
  EXPECT_FALSE(e.cap.has_value());
  EXPECT_FALSE(assign_field(e, "speed", "1"));
  for (auto [key, text, message] : {std::tuple{"count", "1.5", "expected an integer"},
                                    {"rate", "fast", "expected a number"},
                                    {"flag", "maybe", "expected true or false"},
                                    {"seed", "-1", "non-negative"},
                                    {"tolerances", "1e-2,x", "expected a list of numbers"},
                                    {"widths", "64,,64", "expected a list of integers"}}) {
    SCOPED_TRACE(key);
    try {
      assign_field(e, key, text);
      ADD_FAILURE() << "accepted " << text;
    } catch (const std::invalid_argument& ex) {
      EXPECT_THAT(ex.what(), HasSubstr(message));
      EXPECT_THAT(ex.what(), HasSubstr(std::string(key) + "=" + text));
    }
  }
}

TEST(FieldTable, HelpTextListsEveryFieldWithDefaultRangeAndDoc) {
  const std::string help = describe_fields<Example>();
  EXPECT_THAT(help, HasSubstr("rate = 0.5  (in (0, 1))"));
  EXPECT_THAT(help, HasSubstr("count = 3  (>= 1)"));
  EXPECT_THAT(help, HasSubstr("colour = \"green\"  (one of red, green)"));
  EXPECT_THAT(help, HasSubstr("a flag"));
}

}  // namespace
}  // namespace fisherkit::solvers
