#include "util/time.h"

#include <gtest/gtest.h>

namespace inspectmap {
namespace {

TEST(Time, ParsesSecondsExactly) {
  EXPECT_EQ(*ParseSecondsExact("1305031102.175304"), 1305031102175304000);
  EXPECT_EQ(*ParseSecondsExact("0.000000001"), 1);
  EXPECT_EQ(*ParseSecondsExact("12"), 12 * kNsPerSecond);
  EXPECT_EQ(*ParseSecondsExact("-1.5"), -1'500'000'000);
  EXPECT_EQ(*ParseSecondsExact("1.0000000005"), 1'000'000'001);  // rounds 10th digit
  EXPECT_EQ(*ParseSecondsExact(".5"), 500'000'000);
  EXPECT_FALSE(ParseSecondsExact("1.2.3"));
  EXPECT_FALSE(ParseSecondsExact("abc"));
  EXPECT_FALSE(ParseSecondsExact(""));
  EXPECT_FALSE(ParseSecondsExact("nan"));
}

TEST(Time, ParsesNanoseconds) {
  EXPECT_EQ(*ParseNanoseconds("1403715273262142976"), 1403715273262142976);
  EXPECT_FALSE(ParseNanoseconds("1403715273.26"));
}

TEST(Time, FormatsSecondsRoundTrip) {
  EXPECT_EQ(FormatSeconds(1305031102175304000, 6), "1305031102.175304");
  EXPECT_EQ(FormatSeconds(1999999999, 6), "2.000000");
  EXPECT_EQ(FormatSeconds(-1500000000, 3), "-1.500");
  EXPECT_EQ(*ParseSecondsExact(FormatSeconds(1403715273262142976)), 1403715273262142976);
  EXPECT_NEAR(NsToSeconds(1403715273262142976), 1403715273.262143, 1e-6);
  EXPECT_EQ(SecondsToNs(0.25), 250'000'000);
}

}  // namespace
}  // namespace inspectmap
