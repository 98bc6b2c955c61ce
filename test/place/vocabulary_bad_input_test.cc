// Corrupt vocabulary files, one named test per case. A small vocabulary is trained and
// written, then bytes at offsets computed from the file format (lib/place/vocabulary.cc,
// docs/formats.md "Vocabulary file") are changed and the CRC-32 footer is recomputed,
// so that the reader's structural check (not the checksum) must catch each one:
// Vocabulary::Read must throw an InputError "FILE: at byte N: WHAT".
//
// Layout (little-endian): magic[8] @0, version u32 @8, descriptor type string (u32
// length + "orb256") @12, descriptor bytes u32 @22, branching u32 @26, depth u32 @30,
// training images u32 @34, node count u64 @38, nodes @46 (49 bytes each: first_child
// u32, children u32, word i32, parent u32, level u8, centre[32]), word count u64, words
// (node u32, weight f32), CRC-32 u32 of everything before it.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include "place/vocabulary.h"
#include "support/test_support.h"
#include "util/binary_io.h"
#include "util/error.h"

namespace inspectmap::place {
namespace {

namespace fs = std::filesystem;

constexpr uint64_t kBranchingAt = 26, kDepthAt = 30, kNodeCountAt = 38, kNodesAt = 46;
constexpr uint64_t kNodeBytes = 49, kWordBytes = 8;
// Offsets inside a node record.
constexpr uint64_t kFirstChild = 0, kChildren = 4, kWord = 8, kParent = 12, kLevel = 16;

template <typename T>
T Get(const std::string& data, uint64_t at) {
  T v;
  std::memcpy(&v, data.data() + at, sizeof(T));  // the test hosts are little-endian
  return v;
}
template <typename T>
void Put(std::string* data, uint64_t at, T v) {
  std::memcpy(data->data() + at, &v, sizeof(T));
}

// Where things are in one vocabulary file.
struct Layout {
  uint64_t nodes = 0;
  uint64_t word_count_at = 0;  // the u64 word count
  uint64_t words_at = 0;       // the first word record
  uint64_t words = 0;
  uint64_t body_end = 0;  // the CRC footer
  uint64_t Node(uint64_t i, uint64_t field) const { return kNodesAt + i * kNodeBytes + field; }
  uint64_t Word(uint64_t i) const { return words_at + i * kWordBytes; }
};

Layout LayoutOf(const std::string& data) {
  Layout l;
  l.nodes = Get<uint64_t>(data, kNodeCountAt);
  l.word_count_at = kNodesAt + l.nodes * kNodeBytes;
  l.words = Get<uint64_t>(data, l.word_count_at);
  l.words_at = l.word_count_at + 8;
  l.body_end = l.words_at + l.words * kWordBytes;
  return l;
}

// Recomputes the CRC-32 footer over everything before it.
void FixCrc(std::string* data) {
  const size_t body = data->size() - 4;
  Put<uint32_t>(data, body, Crc32(data->data(), body));
}

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A vocabulary of branching 3, depth 2 over random descriptors (13 nodes: root, 3
// inner nodes, 9 leaves = words), as file bytes.
const std::string& GoodFile() {
  static const std::string bytes = [] {
    std::mt19937 rng(11);
    std::vector<std::vector<Descriptor>> images(5);
    for (auto& image : images) {
      image.resize(40);
      for (auto& d : image)
        for (auto& b : d) b = static_cast<uint8_t>(rng());
    }
    VocabularyOptions o;
    o.branching = 3;
    o.depth = 2;
    test::TempDir dir;
    Vocabulary::Train(images, o).Write(dir / "v.bin");
    return ReadBytes(dir / "v.bin");
  }();
  return bytes;
}

struct Case {
  Case(std::string name, std::function<uint64_t(std::string*, const Layout&)> corrupt,
       std::string phrase, bool keep_crc = false)
      : name(std::move(name)),
        corrupt(std::move(corrupt)),
        phrase(std::move(phrase)),
        keep_crc(keep_crc) {}
  std::string name;
  // Corrupts `data` (the CRC is recomputed afterwards unless `keep_crc`); returns the
  // byte offset the error must name.
  std::function<uint64_t(std::string* data, const Layout& l)> corrupt;
  std::string phrase;
  bool keep_crc;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

std::vector<Case> Cases() {
  std::vector<Case> c;
  c.emplace_back(
      "UnsupportedVersion2",
      [](std::string* d, const Layout&) {
        Put<uint32_t>(d, 8, 2);
        return uint64_t{8};
      },
      "unsupported vocabulary file version 2 (this build reads version 1)");
  c.emplace_back(
      "UnsupportedVersion0",
      [](std::string* d, const Layout&) {
        Put<uint32_t>(d, 8, 0);
        return uint64_t{8};
      },
      "unsupported vocabulary file version 0");
  c.emplace_back(
      "DescriptorOf64Bytes",
      [](std::string* d, const Layout&) {
        Put<uint32_t>(d, 22, 64);
        return uint64_t{12};
      },
      "vocabulary of descriptor \"orb256\" (64 bytes); inspectmap matches ORB");
  c.emplace_back(
      "BranchingOne",
      [](std::string* d, const Layout&) {
        Put<uint32_t>(d, kBranchingAt, 1);
        return kBranchingAt;
      },
      "branching 1 or depth 2 out of range (2..64, 1..8; file corrupt)");
  c.emplace_back(
      "Branching65",
      [](std::string* d, const Layout&) {
        Put<uint32_t>(d, kBranchingAt, 65);
        return kBranchingAt;
      },
      "branching 65 or depth 2 out of range");
  c.emplace_back(
      "DepthZero",
      [](std::string* d, const Layout&) {
        Put<uint32_t>(d, kDepthAt, 0);
        return kBranchingAt;
      },
      "branching 3 or depth 0 out of range");
  c.emplace_back(
      "DepthNine",
      [](std::string* d, const Layout&) {
        Put<uint32_t>(d, kDepthAt, 9);
        return kBranchingAt;
      },
      "branching 3 or depth 9 out of range");
  c.emplace_back(
      "NoNodes",
      [](std::string* d, const Layout&) {
        Put<uint64_t>(d, kNodeCountAt, 0);
        return kNodesAt;
      },
      "the vocabulary has no nodes");
  c.emplace_back(
      "NodeCountBeyondTheFile",
      [](std::string* d, const Layout&) {
        Put<uint64_t>(d, kNodeCountAt, uint64_t{1} << 40);
        return kNodeCountAt;
      },
      "bad count: 1099511627776 nodes of at least 49 bytes each cannot fit");
  c.emplace_back(
      "RootsFirstChildIsItself",
      [](std::string* d, const Layout& l) {
        Put<uint32_t>(d, l.Node(0, kFirstChild), 0);
        return l.Node(0, 0);
      },
      "node 0 links outside the tree (file corrupt)");
  c.emplace_back(
      "RootsChildrenRunPastTheLastNode",
      [](std::string* d, const Layout& l) {
        Put<uint32_t>(d, l.Node(0, kChildren), static_cast<uint32_t>(l.nodes));
        return l.Node(0, 0);
      },
      "node 0 links outside the tree (file corrupt)");
  c.emplace_back(
      "InnerNodesChildrenRunPastTheLastNode",
      [](std::string* d, const Layout& l) {
        Put<uint32_t>(d, l.Node(1, kFirstChild), static_cast<uint32_t>(l.nodes - 1));
        return l.Node(1, 0);
      },
      "node 1 links outside the tree (file corrupt)");
  c.emplace_back(
      "NodesParentIsItself",
      [](std::string* d, const Layout& l) {
        Put<uint32_t>(d, l.Node(1, kParent), 1);
        return l.Node(1, 0);
      },
      "node 1 links outside the tree (file corrupt)");
  c.emplace_back(
      "LeafsParentIsALaterNode",
      [](std::string* d, const Layout& l) {
        Put<uint32_t>(d, l.Node(4, kParent), 0xFFFFFFFFu);
        return l.Node(4, 0);
      },
      "node 4 links outside the tree (file corrupt)");
  c.emplace_back(
      "NodeLevelBelowTheDepth",
      [](std::string* d, const Layout& l) {
        Put<uint8_t>(d, l.Node(1, kLevel), 3);
        return l.Node(1, 0);
      },
      "node 1 links outside the tree (file corrupt)");
  c.emplace_back(
      "WordPointsAtTheRoot",
      [](std::string* d, const Layout& l) {
        Put<uint32_t>(d, l.Word(0), 0);
        return l.Word(0);
      },
      "word 0 does not match its leaf or has a bad weight (file corrupt)");
  c.emplace_back(
      "WordPointsPastTheNodes",
      [](std::string* d, const Layout& l) {
        Put<uint32_t>(d, l.Word(1), static_cast<uint32_t>(l.nodes));
        return l.Word(1);
      },
      "word 1 does not match its leaf");
  c.emplace_back(
      "WordWithNegativeWeight",
      [](std::string* d, const Layout& l) {
        Put<float>(d, l.Word(2) + 4, -1.0f);
        return l.Word(2);
      },
      "word 2 does not match its leaf or has a bad weight");
  c.emplace_back(
      "WordWithNanWeight",
      [](std::string* d, const Layout& l) {
        Put<float>(d, l.Word(0) + 4, std::numeric_limits<float>::quiet_NaN());
        return l.Word(0);
      },
      "word 0 does not match its leaf or has a bad weight");
  c.emplace_back(
      "NoWords",
      [](std::string* d, const Layout& l) {
        Put<uint64_t>(d, l.word_count_at, 0);
        d->erase(l.words_at, l.words * kWordBytes);
        return l.words_at;
      },
      "the vocabulary has no words");
  c.emplace_back(
      "InnerNodeHoldsAWord",
      [](std::string* d, const Layout& l) {
        Put<int32_t>(d, l.Node(0, kWord), 0);
        return l.body_end;
      },
      "node 0: leaves and words disagree (file corrupt)");
  c.emplace_back(
      "TrailingBytesBeforeTheFooter",
      [](std::string* d, const Layout& l) {
        d->insert(l.body_end, "extra");
        return l.body_end;
      },
      "unexpected bytes after the word list (file corrupt)");
  c.emplace_back(
      "TrailingBytesAfterTheFooter",
      [](std::string* d, const Layout& l) {
        d->append("extra");
        return l.body_end;
      },
      "unexpected bytes after the word list (file corrupt)", /*keep_crc=*/true);
  return c;
}

class VocabularyBadInput : public ::testing::TestWithParam<Case> {};

TEST_P(VocabularyBadInput, ThrowsInputErrorNamingFileOffsetAndProblem) {
  const Case& c = GetParam();
  const std::string& good = GoodFile();
  const Layout l = LayoutOf(good);
  ASSERT_EQ(l.body_end + 4, good.size()) << "the test's view of the format is wrong";
  std::string data = good;
  const uint64_t offset = c.corrupt(&data, l);
  if (!c.keep_crc) FixCrc(&data);
  test::TempDir dir;
  const fs::path path = dir / "vocab.bin";
  test::WriteText(path, data);
  try {
    Vocabulary::Read(path);
    ADD_FAILURE() << "no InputError: the corrupt vocabulary was read";
  } catch (const InputError& e) {
    const std::string what = e.what();
    RecordProperty("error", ::inspectmap::test::WithoutFolder(what, dir.path()));
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_EQ(e.file(), path.string()) << what;
    EXPECT_EQ(e.line(), 0) << what;
    const std::string prefix = path.string() + ": at byte " + std::to_string(offset) + ": ";
    EXPECT_EQ(what.rfind(prefix, 0), 0u) << what << "\n does not start with " << prefix;
    EXPECT_NE(what.find(c.phrase), std::string::npos) << what << "\n lacks: " << c.phrase;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Vocabulary, VocabularyBadInput, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return info.param.name;
                         });

// The cases rely on this shape of the trained tree, and on the file reading back when
// only the CRC is recomputed.
TEST(VocabularyFileLayout, GoodFileHasTheExpectedShape) {
  std::string data = GoodFile();
  const Layout l = LayoutOf(data);
  EXPECT_EQ(l.body_end + 4, data.size());
  EXPECT_EQ(Get<uint32_t>(data, kBranchingAt), 3u);
  EXPECT_EQ(Get<uint32_t>(data, kDepthAt), 2u);
  EXPECT_EQ(l.nodes, 13u);
  EXPECT_EQ(l.words, 9u);
  EXPECT_EQ(Get<uint32_t>(data, l.Node(0, kFirstChild)), 1u);
  EXPECT_EQ(Get<uint32_t>(data, l.Node(0, kChildren)), 3u);
  EXPECT_GT(Get<uint32_t>(data, l.Node(1, kChildren)), 0u);  // node 1 is an inner node
  EXPECT_EQ(Get<uint32_t>(data, l.Node(4, kChildren)), 0u);  // node 4 is a leaf
  EXPECT_EQ(Get<uint8_t>(data, l.Node(4, kLevel)), 2u);
  const std::string before = data;
  FixCrc(&data);
  EXPECT_EQ(data, before);
  test::TempDir dir;
  test::WriteText(dir / "v.bin", data);
  const Vocabulary v = Vocabulary::Read(dir / "v.bin");
  EXPECT_EQ(v.words(), 9);
  EXPECT_EQ(v.branching(), 3);
}

}  // namespace
}  // namespace inspectmap::place
