// summary.json / timing.json split (util/run_summary.h) and per-stage peak memory
// (util/memory.h).
#include "util/run_summary.h"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "support/test_support.h"
#include "util/error.h"
#include "util/memory.h"

namespace inspectmap {
namespace {

TEST(RunSummary, TimingKeys) {
  for (const char* k : {"ms", "wall_s", "peak_rss_mb", "ms_per_frame", "ms_load", "odometry_ms_mean", "timing_ms"})
    EXPECT_TRUE(IsTimingKey(k)) << k;
  for (const char* k : {"frames_processed", "msg", "rms_before", "items", "system", "terms", "msckf"})
    EXPECT_FALSE(IsTimingKey(k)) << k;
}

TEST(RunSummary, SplitMovesTimingsAtAnyDepthAndDropsEmptiedObjects) {
  nlohmann::json s = {{"tracked", 10},
                      {"wall_s", 1.5},
                      {"ms_per_frame", {{"total_mean", 9.0}}},
                      {"localise", {{"ratio", 0.9}, {"ms_per_frame", {{"read_mean", 1.0}}}}},
                      {"merge", {{"ms", {{"ba", 3.0}}}}}};
  const nlohmann::json t = SplitTimings(&s);
  EXPECT_EQ(s, (nlohmann::json{{"tracked", 10}, {"localise", {{"ratio", 0.9}}}}));
  EXPECT_EQ(t, (nlohmann::json{{"wall_s", 1.5},
                               {"ms_per_frame", {{"total_mean", 9.0}}},
                               {"localise", {{"ms_per_frame", {{"read_mean", 1.0}}}}},
                               {"merge", {{"ms", {{"ba", 3.0}}}}}}));
}

TEST(RunSummary, WriteThenReadMergesBothFiles) {
  test::TempDir dir;
  WriteSummaryFiles(dir.path(), {{"tracked", 3}, {"localise", {{"ratio", 1.0}, {"ms_load", 2.0}}}});
  const std::string summary = test::ReadText(dir / "summary.json");
  EXPECT_EQ(summary.find("ms_load"), std::string::npos) << summary;
  const nlohmann::json timing = nlohmann::json::parse(test::ReadText(dir / "timing.json"));
  EXPECT_DOUBLE_EQ(timing["localise"]["ms_load"].get<double>(), 2.0);
  EXPECT_GT(timing["peak_rss_mb"].get<double>(), 1.0);
  const nlohmann::json merged = ReadSummaryFiles(dir.path());
  EXPECT_EQ(merged["tracked"], 3);
  EXPECT_DOUBLE_EQ(merged["localise"]["ratio"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(merged["localise"]["ms_load"].get<double>(), 2.0);
}

TEST(RunSummary, OldFolderWithoutTimingAndBadJsonNamesTheFile) {
  test::TempDir dir;
  test::WriteText(dir / "summary.json", "{\"tracked\": 4, \"wall_s\": 2}\n");
  EXPECT_EQ(ReadSummaryFiles(dir.path())["wall_s"], 2);
  EXPECT_TRUE(ReadSummaryFiles(dir / "absent").empty());
  test::WriteText(dir / "timing.json", "{\"wall_s\": ");
  try {
    ReadSummaryFiles(dir.path());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("timing.json"), std::string::npos) << e.what();
  }
}

TEST(Memory, PeakFollowsAnAllocationAndResets) {
  ASSERT_TRUE(ResetPeakRss());
  const double before = PeakRssMb();
  {
    std::vector<char> big(256u << 20);
    std::memset(big.data(), 1, big.size());  // touch every page
    EXPECT_GT(PeakRssMb(), before + 200.0);
  }
  // Freed (a block this large goes back to the kernel): a reset forgets the peak.
  ASSERT_TRUE(ResetPeakRss());
  EXPECT_LT(PeakRssMb(), before + 100.0);
}

}  // namespace
}  // namespace inspectmap
