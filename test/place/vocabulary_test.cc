#include "place/vocabulary.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <set>

#include "features/orb_extractor.h"
#include "io/image_io.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap::place {
namespace {

std::vector<Descriptor> ToDescriptors(const cv::Mat& m) {
  std::vector<Descriptor> out(static_cast<size_t>(m.rows));
  for (int r = 0; r < m.rows; ++r) std::memcpy(out[static_cast<size_t>(r)].data(), m.ptr(r), 32);
  return out;
}

// `clusters` random centres; each image holds descriptors of a few clusters with
// `flips` random bits flipped.
std::vector<std::vector<Descriptor>> Clustered(int clusters, int images, int per_image, int flips,
                                               std::vector<std::vector<int>>* labels) {
  std::mt19937 rng(7);
  std::vector<Descriptor> centres(static_cast<size_t>(clusters));
  for (auto& c : centres)
    for (auto& b : c) b = static_cast<uint8_t>(rng());
  std::vector<std::vector<Descriptor>> out(static_cast<size_t>(images));
  labels->assign(static_cast<size_t>(images), {});
  for (int i = 0; i < images; ++i)
    for (int k = 0; k < per_image; ++k) {
      const int c = static_cast<int>(rng() % static_cast<unsigned>(clusters));
      Descriptor d = centres[static_cast<size_t>(c)];
      for (int f = 0; f < flips; ++f) {
        const int bit = static_cast<int>(rng() % 256);
        d[static_cast<size_t>(bit / 8)] ^= static_cast<uint8_t>(1u << (bit % 8));
      }
      out[static_cast<size_t>(i)].push_back(d);
      (*labels)[static_cast<size_t>(i)].push_back(c);
    }
  return out;
}

TEST(Vocabulary, WordsSeparateClustersOfDescriptors) {
  std::vector<std::vector<int>> labels;
  const auto images = Clustered(8, 20, 50, 10, &labels);
  VocabularyOptions o;
  o.branching = 8;
  o.depth = 1;
  const Vocabulary v = Vocabulary::Train(images, o);
  EXPECT_EQ(v.words(), 8);
  // Each cluster maps to one word and no two clusters share one (10 of 256 bits flipped
  // are far closer than two random centres, ~128 bits apart).
  std::map<int, std::set<uint32_t>> words_of;
  std::map<uint32_t, std::set<int>> clusters_of;
  for (size_t i = 0; i < images.size(); ++i)
    for (size_t k = 0; k < images[i].size(); ++k) {
      const uint32_t w = v.Word(images[i][k]);
      words_of[labels[i][k]].insert(w);
      clusters_of[w].insert(labels[i][k]);
    }
  for (const auto& [c, ws] : words_of) EXPECT_EQ(ws.size(), 1u) << "cluster " << c;
  for (const auto& [w, cs] : clusters_of) EXPECT_EQ(cs.size(), 1u) << "word " << w;
}

TEST(Vocabulary, ScoreIsL1AndDatabaseAgreesWithPairwiseScores) {
  std::vector<std::vector<int>> labels;
  const auto images = Clustered(200, 30, 80, 20, &labels);
  VocabularyOptions o;
  o.branching = 6;
  o.depth = 3;
  const Vocabulary v = Vocabulary::Train(images, o);
  Database db;
  std::vector<BowVector> bows;
  for (const auto& im : images) {
    bows.push_back(v.Transform(im));
    db.Add(bows.back());
  }
  for (const BowVector& b : bows) {
    double sum = 0;
    for (const auto& [w, x] : b) sum += x;
    EXPECT_NEAR(sum, 1.0, 1e-5);
    EXPECT_NEAR(Vocabulary::Score(b, b), 1.0, 1e-5);
  }
  // The L1 score by definition, 1 - 0.5 |a - b|_1.
  std::map<uint32_t, double> a, b;
  for (const auto& [w, x] : bows[0]) a[w] = x;
  for (const auto& [w, x] : bows[1]) b[w] = x;
  double l1 = 0;
  for (const auto& [w, x] : a) l1 += std::abs(x - (b.count(w) ? b[w] : 0.0));
  for (const auto& [w, x] : b)
    if (!a.count(w)) l1 += x;
  EXPECT_NEAR(Vocabulary::Score(bows[0], bows[1]), 1.0 - 0.5 * l1, 1e-5);
  // The inverse index gives the same scores as scoring every pair, best first.
  const auto result = db.Query(bows[5], 0, 20);
  ASSERT_FALSE(result.empty());
  for (size_t k = 0; k < result.size(); ++k) {
    EXPECT_LT(result[k].first, 20);
    EXPECT_NEAR(result[k].second, Vocabulary::Score(bows[5], bows[static_cast<size_t>(result[k].first)]), 1e-5);
    if (k > 0) {
      EXPECT_LE(result[k].second, result[k - 1].second);
    }
  }
  EXPECT_EQ(result.front().first, 5);
  EXPECT_EQ(db.Query(bows[5], 3).size(), 3u);
}

TEST(Vocabulary, DirectIndexGroupsFeaturesByAncestor) {
  std::vector<std::vector<int>> labels;
  const auto images = Clustered(50, 10, 100, 15, &labels);
  VocabularyOptions o;
  o.branching = 5;
  o.depth = 3;
  const Vocabulary v = Vocabulary::Train(images, o);
  FeatureVector fv;
  v.Transform(images[0], &fv, 1);
  size_t n = 0;
  for (const auto& [node, idx] : fv) {
    n += idx.size();
    for (int i : idx) {
      uint32_t at = 0;
      v.Word(images[0][static_cast<size_t>(i)], 1, &at);
      EXPECT_EQ(at, node);
    }
  }
  EXPECT_EQ(n, images[0].size());
}

TEST(Vocabulary, TrainingIsDeterministicAndTheFileRoundTrips) {
  std::vector<std::vector<int>> labels;
  const auto images = Clustered(100, 20, 60, 20, &labels);
  VocabularyOptions o;
  o.branching = 4;
  o.depth = 3;
  test::TempDir dir;
  Vocabulary::Train(images, o).Write(dir / "a.bin");
  Vocabulary::Train(images, o).Write(dir / "b.bin");
  auto bytes = [](const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  EXPECT_EQ(bytes(dir / "a.bin"), bytes(dir / "b.bin"));
  const Vocabulary v = Vocabulary::Read(dir / "a.bin");
  const Vocabulary t = Vocabulary::Train(images, o);
  EXPECT_EQ(v.words(), t.words());
  EXPECT_EQ(v.training_images(), 20);
  for (const auto& im : images) EXPECT_EQ(v.Transform(im), t.Transform(im));
}

TEST(Vocabulary, BadFilesGiveOneLineNamingTheFileAndOffset) {
  std::vector<std::vector<int>> labels;
  const auto images = Clustered(30, 5, 40, 10, &labels);
  test::TempDir dir;
  VocabularyOptions o;
  o.branching = 3;
  o.depth = 2;
  Vocabulary::Train(images, o).Write(dir / "v.bin");
  std::ifstream in(dir / "v.bin", std::ios::binary);
  const std::string good((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto write = [&](const std::string& name, const std::string& data) {
    std::ofstream(dir / name, std::ios::binary) << data;
    return dir / name;
  };
  auto message = [](const std::filesystem::path& p) {
    try {
      Vocabulary::Read(p);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(dir / "missing.bin").find("does not exist"), std::string::npos);
  const std::string truncated = message(write("t.bin", good.substr(0, good.size() / 2)));
  EXPECT_NE(truncated.find("t.bin"), std::string::npos) << truncated;
  EXPECT_NE(truncated.find("at byte"), std::string::npos) << truncated;
  EXPECT_NE(truncated.find("truncated"), std::string::npos) << truncated;
  EXPECT_NE(message(write("m.bin", "not a vocabulary")).find("magic"), std::string::npos);
  // Another descriptor type: the header's type string (after magic and version).
  std::string other = good;
  other.replace(16, 6, "sift32");
  EXPECT_NE(message(write("o.bin", other)).find("descriptor \"sift32\""), std::string::npos);
  std::string flipped = good;
  flipped[46 + 17 + 5] ^= 0x5a;  // a byte of the first node's centre
  EXPECT_NE(message(write("c.bin", flipped)).find("checksum"), std::string::npos);
  EXPECT_EQ(message(write("e.bin", good)), "no error");
  EXPECT_EQ(truncated.find('\n'), std::string::npos);
}

TEST(Vocabulary, OptionsAreChecked) {
  VocabularyOptions o;
  o.branching = 1;
  EXPECT_THROW(o.Check(), InputError);
  o = {};
  o.depth = 9;
  EXPECT_THROW(o.Check(), InputError);
  EXPECT_THROW(Vocabulary::Train({}, VocabularyOptions{}), InputError);
}

// Real images: frames of two TUM sequences (fr1/xyz, fr1/desk); each frame's best match
// among the other frames is a frame of its own sequence.
TEST(Vocabulary, RealFramesRecogniseTheirOwnSequence) {
  IM_REQUIRE_SHARED_DATA("tum/rgbd_dataset_freiburg1_desk/rgb");
  IM_REQUIRE_SHARED_DATA("tum/rgbd_dataset_freiburg1_xyz/rgb");
  OrbExtractor orb(OrbExtractorOptions{});
  std::vector<std::vector<Descriptor>> images;
  std::vector<int> sequence;
  int s = 0;
  for (const char* seq : {"rgbd_dataset_freiburg1_xyz", "rgbd_dataset_freiburg1_desk"}) {
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(test::SharedDataDir() / "tum" / seq / "rgb"))
      files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (size_t i = 0; i < files.size(); i += 3) {
      images.push_back(ToDescriptors(orb.Extract(LoadImage(files[i], ImageLoadMode::kGray)).descriptors));
      sequence.push_back(s);
    }
    ++s;
  }
  ASSERT_GE(images.size(), 12u);
  VocabularyOptions o;
  o.branching = 8;
  o.depth = 3;
  const Vocabulary v = Vocabulary::Train(images, o);
  Database db;
  std::vector<BowVector> bows;
  for (const auto& im : images) db.Add(bows.emplace_back(v.Transform(im)));
  int right = 0;
  for (size_t i = 0; i < bows.size(); ++i) {
    const auto r = db.Query(bows[i], 2);
    ASSERT_EQ(r.size(), 2u);
    EXPECT_EQ(r[0].first, static_cast<int>(i));
    right += sequence[static_cast<size_t>(r[1].first)] == sequence[i];
  }
  EXPECT_EQ(right, static_cast<int>(bows.size()));
}

}  // namespace
}  // namespace inspectmap::place
