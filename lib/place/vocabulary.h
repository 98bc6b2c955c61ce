// Place recognition with a bag of binary words (issue 18): a vocabulary tree over
// 256-bit ORB descriptors and a keyframe database with an inverse index.
//
// Written for inspectmap after DBoW2 (Galvez-Lopez and Tardos, "Bags of binary words for
// fast place recognition in image sequences", T-RO 2012), which Debian does not
// package: hierarchical k-means++ with the Hamming distance (a cluster's centre is the
// bitwise majority of its descriptors), `branching` children per node and `depth`
// levels; the leaves are the words. A word's weight is its inverse document frequency
// idf = ln(N / n_i) over the N training images (n_i of them hold the word); an image's
// bag-of-words vector holds tf-idf weights and is L1-normalised, and two vectors score
// s = 1 - 0.5 |v/|v| - w/|w||_1 in [0, 1] (DBoW2's L1 score). The direct index
// (FeatureVector) groups an image's features by their ancestor `levels_up` above the
// leaves, so matching can be restricted to features that share a node.
//
// Vocabulary files (`vocab.bin`, docs/formats.md "Vocabulary file") are versioned
// little-endian binaries with the descriptor type in the header and a CRC-32 footer;
// reading names the file and the byte offset of what is wrong.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "util/options.h"

namespace inspectmap::place {

using Descriptor = std::array<uint8_t, 32>;  // ORB, 256 bits

int Hamming(const Descriptor& a, const Descriptor& b);

struct VocabularyOptions {
  int branching = 10;          // children per node (k of k-means) [-], 2..64
  int depth = 4;               // levels below the root [-], 1..8; words <= branching^depth
  int kmeans_iterations = 10;  // Lloyd iterations per node after k-means++ seeding [-]
  int64_t seed = 1;            // k-means++ seeding (results are deterministic per seed)

  void Visit(OptionVisitor& v) {
    v.Field("branching", &branching, "children per vocabulary node (k of k-means), 2..64");
    v.Field("depth", &depth, "levels of the vocabulary tree below the root, 1..8");
    v.Field("kmeans_iterations", &kmeans_iterations, "k-means iterations per node after seeding");
    v.Field("seed", &seed, "k-means++ seed");
  }
  // Throws InputError naming the first bad option.
  void Check() const;
};

// Sparse tf-idf vector: (word, weight) sorted by word, L1-normalised.
using BowVector = std::vector<std::pair<uint32_t, float>>;
// Node id (at `levels_up` above the leaves) -> indices of the image's features under it.
using FeatureVector = std::map<uint32_t, std::vector<int>>;

class Vocabulary {
 public:
  Vocabulary() = default;

  // Trains on the descriptors of `images` (one list per image; images give the idf).
  // Throws InputError if options.Check() fails or there are no descriptors.
  static Vocabulary Train(const std::vector<std::vector<Descriptor>>& images,
                          const VocabularyOptions& options);

  // Throws InputError (file, byte offset, what) for a missing, truncated or corrupt file,
  // another descriptor type or an unsupported version.
  static Vocabulary Read(const std::filesystem::path& path);
  // Writes atomically. Throws RuntimeError on I/O failure.
  void Write(const std::filesystem::path& path) const;

  bool empty() const { return words_.empty(); }
  int words() const { return static_cast<int>(words_.size()); }
  int branching() const { return branching_; }
  int depth() const { return depth_; }
  const std::string& descriptor_type() const { return descriptor_type_; }
  int training_images() const { return training_images_; }

  // The word of one descriptor, and its ancestor `levels_up` above the leaf (or the
  // node just below the root if the tree is shallower) when `node` is given.
  uint32_t Word(const Descriptor& d, int levels_up = 0, uint32_t* node = nullptr) const;
  float Weight(uint32_t word) const;
  // The image's bag of words (and direct index when `features` is given).
  BowVector Transform(const std::vector<Descriptor>& descriptors, FeatureVector* features = nullptr,
                      int levels_up = 4) const;

  // DBoW2's L1 score of two normalised vectors, in [0, 1] (1: the same).
  static double Score(const BowVector& a, const BowVector& b);

 private:
  struct Node {
    Descriptor centre{};
    uint32_t first_child = 0;  // children are first_child .. first_child + children - 1
    uint32_t children = 0;     // 0: a leaf (a word)
    int32_t word = -1;
    uint32_t parent = 0;
    uint8_t level = 0;  // root 0
  };
  std::vector<Node> nodes_;       // [0] is the root
  std::vector<uint32_t> words_;   // word -> node
  std::vector<float> idf_;        // word -> weight
  int branching_ = 0, depth_ = 0, training_images_ = 0;
  std::string descriptor_type_ = "orb256";
};

// Keyframes' bags of words with an inverse index (word -> entries holding it), queried
// by L1 score.
class Database {
 public:
  // Returns the entry's index (0, 1, ... in order of addition).
  int Add(BowVector v);
  int size() const { return static_cast<int>(entries_.size()); }
  const BowVector& entry(int i) const { return entries_.at(static_cast<size_t>(i)); }
  // Entries sharing at least one word with `v`, among the first `max_entry` (exclusive;
  // < 0: all), with their L1 scores, best first; at most `max_results` (0: all).
  std::vector<std::pair<int, double>> Query(const BowVector& v, int max_results = 0, int max_entry = -1) const;

 private:
  std::vector<BowVector> entries_;
  std::map<uint32_t, std::vector<std::pair<int, float>>> inverse_;
};

}  // namespace inspectmap::place
