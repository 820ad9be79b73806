#include "fisherkit/agent/progress.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

using namespace fisherkit::agent;
using ::testing::HasSubstr;

namespace {
std::string read_all(std::FILE* f) {
  std::rewind(f);
  std::string s;
  char buf[256];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  return s;
}
}  // namespace

TEST(ProgressReporter, PlainModePrintsWholeLinesWithStatusRateAndEta) {
  std::FILE* f = std::tmpfile();
  ProgressOptions o;
  o.label = "train";
  o.terminal = 0;
  o.plain_interval_seconds = 0;
  ProgressReporter p(10, o, f);
  EXPECT_FALSE(p.terminal());
  p.update(3, "return 20");
  p.finish("return 25");
  const std::string out = read_all(f);
  EXPECT_THAT(out, HasSubstr("train 3/10 (30%) return 20"));
  EXPECT_THAT(out, HasSubstr("ep/s"));
  EXPECT_THAT(out, HasSubstr("eta"));
  EXPECT_EQ(out.find('\r'), std::string::npos);
  std::fclose(f);
}

TEST(ProgressReporter, PlainModeIsThrottled) {
  std::FILE* f = std::tmpfile();
  ProgressOptions o;
  o.terminal = 0;
  o.plain_interval_seconds = 3600;
  ProgressReporter p(100, o, f);
  for (int i = 1; i <= 50; ++i) p.update(i, "x");
  const std::string out = read_all(f);
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1);  // only the first update printed
  std::fclose(f);
}

TEST(ProgressReporter, TerminalModeRedrawsOneLine) {
  std::FILE* f = std::tmpfile();
  ProgressOptions o;
  o.terminal = 1;
  o.bar_interval_seconds = 0;
  ProgressReporter p(4, o, f);
  p.update(2, "best100 -");
  p.finish("done");
  const std::string out = read_all(f);
  EXPECT_THAT(out, HasSubstr("\r"));
  EXPECT_THAT(out, HasSubstr("[############............] 2/4"));
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1);
  std::fclose(f);
}

TEST(FormatDuration, ReadsNaturally) {
  EXPECT_EQ(format_duration(12.2), "12s");
  EXPECT_EQ(format_duration(185), "3m05s");
  EXPECT_EQ(format_duration(3720), "1h02m");
  EXPECT_EQ(format_duration(-1), "?");
}
