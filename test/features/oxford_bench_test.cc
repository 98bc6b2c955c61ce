// The Oxford benchmark's figures (docs/features.md): plain ORB, homogenised ORB and the
// "strongest" control (plain ORB's selection in our pipeline) on the five shared sets,
// with the protocol of RunOxfordBench. Deterministic; the margins catch a change of a
// point in accuracy before MAGSAC and of two after it.
#include "features/oxford_bench.h"

#include <gtest/gtest.h>

#include <map>

#include "support/test_support.h"

namespace inspectmap {
namespace {

using test::SharedDataDir;

// Accuracy before / after MAGSAC [%] as measured (docs/features.md; issue 5, session 4:
// FAST once per level, so non-maximum suppression sees across cell borders).
struct Recorded {
  double orb_before, orb_after, ours_before, ours_after;
};
const std::map<std::string, Recorded> kRecorded = {
    {"bikes", {86.3, 97.5, 82.3, 94.6}}, {"boat", {83.7, 93.5, 70.7, 89.1}},
    {"graf", {42.1, 62.5, 37.6, 59.5}},  {"leuven", {91.2, 99.0, 90.6, 99.7}},
    {"bark", {63.5, 86.2, 65.4, 98.5}},
};

TEST(OxfordBenchTest, FiguresOfPlainHomogenisedAndControlOrb) {
  for (const char* set : {"bikes", "boat", "graf", "leuven", "bark"}) {
    const std::string file = std::string("oxford/") + set + "/H1to6p";
    IM_REQUIRE_SHARED_DATA(file);
  }
  OxfordBenchOptions o;
  o.methods = {"orb", "orb_homogenised", "orb_homogenised_strongest"};
  const std::vector<OxfordSetResult> results = RunOxfordBench(SharedDataDir() / "oxford", o);
  ASSERT_EQ(results.size(), 15u);
  std::map<std::string, std::map<std::string, const OxfordSetResult*>> by;
  for (const OxfordSetResult& r : results) by[r.set][r.method] = &r;
  for (const auto& [set, rec] : kRecorded) {
    const OxfordSetResult& orb = *by.at(set).at("orb");
    const OxfordSetResult& ours = *by.at(set).at("orb_homogenised");
    const OxfordSetResult& control = *by.at(set).at("orb_homogenised_strongest");
    std::printf(
        "%-6s accuracy before / after [%%]: orb %.1f / %.1f, ours %.1f / %.1f, control %.1f / "
        "%.1f; occupied orb %.3f ours %.3f; entropy orb %.3f ours %.3f\n",
        set.c_str(), 100 * orb.accuracy_before, 100 * orb.accuracy_after,
        100 * ours.accuracy_before, 100 * ours.accuracy_after, 100 * control.accuracy_before,
        100 * control.accuracy_after, orb.occupied_share, ours.occupied_share, orb.entropy,
        ours.entropy);
    // The protocol and both extractors as recorded.
    EXPECT_NEAR(100 * orb.accuracy_before, rec.orb_before, 1.0) << set;
    EXPECT_NEAR(100 * orb.accuracy_after, rec.orb_after, 2.0) << set;
    EXPECT_NEAR(100 * ours.accuracy_before, rec.ours_before, 1.0) << set;
    EXPECT_NEAR(100 * ours.accuracy_after, rec.ours_after, 2.0) << set;
    EXPECT_GE(ours.keypoints, 1000.0) << set;
    EXPECT_LE(ours.keypoints, 1010.0) << set;
    // Homogenised: far more uniform (measured: 40-54 points more cells, +0.18..0.25).
    EXPECT_GT(ours.occupied_share, orb.occupied_share + 0.35) << set;
    EXPECT_GT(ours.entropy, orb.entropy + 0.15) << set;
    // The control isolates the distribution: with plain ORB's selection our pyramid,
    // orientation, coordinates and descriptors match plain ORB (measured -0.9..+5.6
    // points before), and its uniformity is plain ORB's.
    EXPECT_GT(control.accuracy_before, orb.accuracy_before - 0.015) << set;
    EXPECT_NEAR(control.occupied_share, orb.occupied_share, 0.05) << set;
  }
}

}  // namespace
}  // namespace inspectmap
