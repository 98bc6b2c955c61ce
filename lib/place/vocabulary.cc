#include "place/vocabulary.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>

#include "util/atomic_file.h"
#include "util/bit_count.h"
#include "util/binary_io.h"
#include "util/error.h"

namespace inspectmap::place {

int Hamming(const Descriptor& a, const Descriptor& b) { return Hamming256(a.data(), b.data()); }

void VocabularyOptions::Check() const {
  CheckOption(branching >= 2 && branching <= 64, "branching", "must be in 2..64");
  CheckOption(depth >= 1 && depth <= 8, "depth", "must be in 1..8");
  CheckOption(std::pow(static_cast<double>(branching), depth) <= 1e7, "depth",
              "branching^depth must be at most 10 million words");
  CheckOption(kmeans_iterations >= 1 && kmeans_iterations <= 100, "kmeans_iterations", "must be in 1..100");
}

namespace {

// Bitwise majority of the descriptors (ties: 0), the binary k-means centre.
Descriptor Majority(const std::vector<const Descriptor*>& members) {
  std::array<int, 256> ones{};
  for (const Descriptor* d : members)
    for (int b = 0; b < 256; ++b) ones[static_cast<size_t>(b)] += ((*d)[static_cast<size_t>(b / 8)] >> (b % 8)) & 1;
  Descriptor c{};
  const int half = static_cast<int>(members.size());
  for (int b = 0; b < 256; ++b)
    if (2 * ones[static_cast<size_t>(b)] > half) c[static_cast<size_t>(b / 8)] |= static_cast<uint8_t>(1u << (b % 8));
  return c;
}

// k-means++ seeding then Lloyd iterations; returns the centres and each member's cluster.
std::vector<Descriptor> KMeans(const std::vector<const Descriptor*>& members, int k, int iterations,
                               std::mt19937_64& rng, std::vector<int>* assignment) {
  const size_t n = members.size();
  std::vector<Descriptor> centres;
  centres.push_back(*members[std::uniform_int_distribution<size_t>(0, n - 1)(rng)]);
  std::vector<double> d2(n);
  for (size_t i = 0; i < n; ++i) d2[i] = std::pow(Hamming(*members[i], centres[0]), 2);
  while (static_cast<int>(centres.size()) < k) {
    double total = 0;
    for (double v : d2) total += v;
    if (total <= 0) break;  // fewer distinct descriptors than k
    double r = std::uniform_real_distribution<double>(0, total)(rng);
    size_t pick = n - 1;
    for (size_t i = 0; i < n; ++i) {
      r -= d2[i];
      if (r <= 0) {
        pick = i;
        break;
      }
    }
    centres.push_back(*members[pick]);
    for (size_t i = 0; i < n; ++i)
      d2[i] = std::min(d2[i], std::pow(Hamming(*members[i], centres.back()), 2));
  }
  assignment->assign(n, 0);
  for (int it = 0; it < iterations; ++it) {
    bool changed = it == 0;
    for (size_t i = 0; i < n; ++i) {
      int best = 0, best_d = std::numeric_limits<int>::max();
      for (size_t c = 0; c < centres.size(); ++c) {
        const int d = Hamming(*members[i], centres[c]);
        if (d < best_d) best_d = d, best = static_cast<int>(c);
      }
      if ((*assignment)[i] != best) changed = true;
      (*assignment)[i] = best;
    }
    if (!changed) break;
    std::vector<std::vector<const Descriptor*>> groups(centres.size());
    for (size_t i = 0; i < n; ++i) groups[static_cast<size_t>((*assignment)[i])].push_back(members[i]);
    for (size_t c = 0; c < centres.size(); ++c)
      if (!groups[c].empty()) centres[c] = Majority(groups[c]);
  }
  return centres;
}

constexpr char kMagic[8] = {'I', 'M', 'V', 'O', 'C', 'A', 'B', '\0'};
constexpr uint32_t kVersion = 1;
constexpr uint64_t kNodeBytes = 4 + 4 + 4 + 4 + 1 + 32;
constexpr uint64_t kWordBytes = 4 + 4;
constexpr uint64_t kFooterBytes = 4;

}  // namespace

Vocabulary Vocabulary::Train(const std::vector<std::vector<Descriptor>>& images, const VocabularyOptions& o) {
  o.Check();
  std::vector<const Descriptor*> all;
  for (const auto& image : images)
    for (const Descriptor& d : image) all.push_back(&d);
  if (all.empty()) throw InputError("vocabulary training: no descriptors (images without features)");
  Vocabulary v;
  v.branching_ = o.branching;
  v.depth_ = o.depth;
  v.training_images_ = static_cast<int>(images.size());
  std::mt19937_64 rng(static_cast<uint64_t>(o.seed));
  v.nodes_.push_back(Node{});
  v.nodes_[0].centre = Majority(all);
  // Depth-first: split a node's members into `branching` clusters until `depth` levels or
  // fewer members than `branching` remain; the children of a node are contiguous.
  struct Work {
    uint32_t node;
    std::vector<const Descriptor*> members;
  };
  std::vector<Work> stack;
  stack.push_back({0, std::move(all)});
  while (!stack.empty()) {
    Work w = std::move(stack.back());
    stack.pop_back();
    const int level = v.nodes_[w.node].level;
    if (level >= o.depth || static_cast<int>(w.members.size()) < o.branching) continue;  // a leaf
    std::vector<int> assignment;
    const std::vector<Descriptor> centres = KMeans(w.members, o.branching, o.kmeans_iterations, rng, &assignment);
    if (centres.size() < 2) continue;
    const uint32_t first = static_cast<uint32_t>(v.nodes_.size());
    v.nodes_[w.node].first_child = first;
    v.nodes_[w.node].children = static_cast<uint32_t>(centres.size());
    std::vector<std::vector<const Descriptor*>> groups(centres.size());
    for (size_t i = 0; i < w.members.size(); ++i) groups[static_cast<size_t>(assignment[i])].push_back(w.members[i]);
    for (size_t c = 0; c < centres.size(); ++c) {
      Node child;
      child.centre = centres[c];
      child.parent = w.node;
      child.level = static_cast<uint8_t>(level + 1);
      v.nodes_.push_back(child);
    }
    // Pushed in reverse so the first child is split first (the order only fixes ids).
    for (size_t c = centres.size(); c-- > 0;) stack.push_back({first + static_cast<uint32_t>(c), std::move(groups[c])});
  }
  for (uint32_t i = 0; i < v.nodes_.size(); ++i)
    if (v.nodes_[i].children == 0 && i != 0) {
      v.nodes_[i].word = static_cast<int32_t>(v.words_.size());
      v.words_.push_back(i);
    }
  if (v.words_.empty()) {  // one cluster only: the root is the single word
    v.nodes_[0].word = 0;
    v.words_.push_back(0);
  }
  // idf over the training images, each descriptor assigned by descending the tree.
  std::vector<int> images_with(v.words_.size(), 0);
  std::vector<int> last_image(v.words_.size(), -1);
  for (size_t i = 0; i < images.size(); ++i)
    for (const Descriptor& d : images[i]) {
      const uint32_t w = v.Word(d);
      if (last_image[w] != static_cast<int>(i)) last_image[w] = static_cast<int>(i), ++images_with[w];
    }
  v.idf_.resize(v.words_.size());
  const double n = static_cast<double>(images.size());
  for (size_t w = 0; w < v.words_.size(); ++w)
    v.idf_[w] = static_cast<float>(std::log(n / std::max(1, images_with[w])));
  return v;
}

uint32_t Vocabulary::Word(const Descriptor& d, int levels_up, uint32_t* node) const {
  if (nodes_.empty()) throw RuntimeError("vocabulary: empty");
  const int target = std::max(1, depth_ - levels_up);
  uint32_t at = 0, at_target = 0;
  bool have_target = false;
  while (nodes_[at].children > 0) {
    const Node& n = nodes_[at];
    uint32_t best = n.first_child;
    int best_d = std::numeric_limits<int>::max();
    for (uint32_t c = n.first_child; c < n.first_child + n.children; ++c) {
      const int dist = Hamming(d, nodes_[c].centre);
      if (dist < best_d) best_d = dist, best = c;
    }
    at = best;
    if (nodes_[at].level == target) at_target = at, have_target = true;
  }
  if (node) *node = have_target ? at_target : at;
  return static_cast<uint32_t>(nodes_[at].word);
}

float Vocabulary::Weight(uint32_t word) const { return idf_.at(word); }

BowVector Vocabulary::Transform(const std::vector<Descriptor>& descriptors, FeatureVector* features,
                                int levels_up) const {
  if (features) features->clear();
  std::map<uint32_t, float> sum;
  for (size_t i = 0; i < descriptors.size(); ++i) {
    uint32_t node = 0;
    const uint32_t w = Word(descriptors[i], levels_up, features ? &node : nullptr);
    const float weight = idf_[w];
    if (weight > 0) sum[w] += weight;  // tf * idf up to the 1/n factor the L1 norm removes
    if (features) (*features)[node].push_back(static_cast<int>(i));
  }
  BowVector out(sum.begin(), sum.end());
  double total = 0;
  for (const auto& [w, x] : out) total += x;
  if (total > 0)
    for (auto& [w, x] : out) x = static_cast<float>(x / total);
  return out;
}

double Vocabulary::Score(const BowVector& a, const BowVector& b) {
  // 1 - 0.5 |a - b|_1 = sum over shared words of min(a_i, b_i) for L1-normalised a, b.
  double s = 0;
  auto i = a.begin(), j = b.begin();
  while (i != a.end() && j != b.end()) {
    if (i->first < j->first) {
      ++i;
    } else if (j->first < i->first) {
      ++j;
    } else {
      s += std::min(i->second, j->second);
      ++i, ++j;
    }
  }
  return s;
}

void Vocabulary::Write(const std::filesystem::path& path) const {
  ByteWriter w;
  w.PutBytes(kMagic, sizeof(kMagic));
  w.Put<uint32_t>(kVersion);
  w.PutString(descriptor_type_);
  w.Put<uint32_t>(32);
  w.Put<uint32_t>(static_cast<uint32_t>(branching_));
  w.Put<uint32_t>(static_cast<uint32_t>(depth_));
  w.Put<uint32_t>(static_cast<uint32_t>(training_images_));
  w.Put<uint64_t>(nodes_.size());
  for (const Node& n : nodes_) {
    w.Put<uint32_t>(n.first_child);
    w.Put<uint32_t>(n.children);
    w.Put<int32_t>(n.word);
    w.Put<uint32_t>(n.parent);
    w.Put<uint8_t>(n.level);
    w.PutBytes(n.centre.data(), n.centre.size());
  }
  w.Put<uint64_t>(words_.size());
  for (size_t i = 0; i < words_.size(); ++i) {
    w.Put<uint32_t>(words_[i]);
    w.Put<float>(idf_[i]);
  }
  w.Put<uint32_t>(Crc32(w.buffer().data(), w.buffer().size()));
  AtomicFileWriter out(path, /*binary=*/true);
  out.stream().write(w.buffer().data(), static_cast<std::streamsize>(w.buffer().size()));
  out.Commit();
}

Vocabulary Vocabulary::Read(const std::filesystem::path& path) {
  const std::string file = path.string();
  const std::string data = ReadBinaryFile(path, "vocabulary");
  CheckMagic(file, data, kMagic, "vocabulary", "IMVOCAB");
  const size_t body_end = data.size() >= kFooterBytes ? data.size() - kFooterBytes : 0;
  ByteReader r(file, data, body_end);
  char magic[8];
  r.GetBytes(magic, 8, "magic");
  const uint64_t version_at = r.offset();
  const uint32_t version = r.Get<uint32_t>("version");
  if (version == 0 || version > kVersion)
    r.Fail(version_at, "unsupported vocabulary file version " + std::to_string(version) +
                           " (this build reads version 1)");
  Vocabulary v;
  const uint64_t type_at = r.offset();
  v.descriptor_type_ = r.GetString("descriptor type");
  const uint32_t bytes = r.Get<uint32_t>("descriptor bytes");
  if (v.descriptor_type_ != "orb256" || bytes != 32)
    r.Fail(type_at, "vocabulary of descriptor \"" + v.descriptor_type_ + "\" (" + std::to_string(bytes) +
                        " bytes); inspectmap matches ORB (\"orb256\", 32 bytes)");
  const uint64_t shape_at = r.offset();
  v.branching_ = static_cast<int>(r.Get<uint32_t>("branching"));
  v.depth_ = static_cast<int>(r.Get<uint32_t>("depth"));
  v.training_images_ = static_cast<int>(r.Get<uint32_t>("training images"));
  if (v.branching_ < 2 || v.branching_ > 64 || v.depth_ < 1 || v.depth_ > 8)
    r.Fail(shape_at, "branching " + std::to_string(v.branching_) + " or depth " + std::to_string(v.depth_) +
                         " out of range (2..64, 1..8; file corrupt)");
  const uint64_t nodes = r.GetCount("nodes", kNodeBytes);
  if (nodes == 0) r.Fail(r.offset(), "the vocabulary has no nodes");
  v.nodes_.resize(nodes);
  for (uint64_t i = 0; i < nodes; ++i) {
    const uint64_t at = r.offset();
    Node& n = v.nodes_[i];
    n.first_child = r.Get<uint32_t>("node first child");
    n.children = r.Get<uint32_t>("node children");
    n.word = r.Get<int32_t>("node word");
    n.parent = r.Get<uint32_t>("node parent");
    n.level = r.Get<uint8_t>("node level");
    r.GetBytes(n.centre.data(), 32, "node centre");
    const bool children_ok = n.children == 0 || (n.first_child > i && n.children <= 64 &&
                                                 uint64_t{n.first_child} + n.children <= nodes);
    if (!children_ok || n.level > v.depth_ || (i > 0 && n.parent >= i))
      r.Fail(at, "node " + std::to_string(i) + " links outside the tree (file corrupt)");
  }
  const uint64_t words = r.GetCount("words", kWordBytes);
  v.words_.resize(words);
  v.idf_.resize(words);
  for (uint64_t i = 0; i < words; ++i) {
    const uint64_t at = r.offset();
    v.words_[i] = r.Get<uint32_t>("word node");
    v.idf_[i] = r.Get<float>("word weight");
    if (v.words_[i] >= nodes || v.nodes_[v.words_[i]].word != static_cast<int32_t>(i) ||
        v.nodes_[v.words_[i]].children != 0 || !std::isfinite(v.idf_[i]) || v.idf_[i] < 0)
      r.Fail(at, "word " + std::to_string(i) + " does not match its leaf or has a bad weight (file corrupt)");
  }
  if (words == 0) r.Fail(r.offset(), "the vocabulary has no words");
  if (r.remaining() != 0) r.Fail(r.offset(), "unexpected bytes after the word list (file corrupt)");
  CheckCrcFooter(r, data, body_end);
  // Every leaf must be a word.
  for (size_t i = 0; i < v.nodes_.size(); ++i)
    if ((v.nodes_[i].children == 0) != (v.nodes_[i].word >= 0))
      r.Fail(body_end, "node " + std::to_string(i) + ": leaves and words disagree (file corrupt)");
  return v;
}

int Database::Add(BowVector v) {
  const int id = static_cast<int>(entries_.size());
  for (const auto& [w, x] : v) inverse_[w].emplace_back(id, x);
  entries_.push_back(std::move(v));
  return id;
}

std::vector<std::pair<int, double>> Database::Query(const BowVector& v, int max_results, int max_entry) const {
  const int limit = max_entry < 0 ? size() : std::min(max_entry, size());
  std::vector<double> score(static_cast<size_t>(limit), 0.0);
  std::vector<char> touched(static_cast<size_t>(limit), 0);
  for (const auto& [w, x] : v) {
    const auto it = inverse_.find(w);
    if (it == inverse_.end()) continue;
    for (const auto& [id, y] : it->second) {
      if (id >= limit) break;  // entries are in order of addition
      score[static_cast<size_t>(id)] += std::min(x, y);
      touched[static_cast<size_t>(id)] = 1;
    }
  }
  std::vector<std::pair<int, double>> out;
  for (int i = 0; i < limit; ++i)
    if (touched[static_cast<size_t>(i)]) out.emplace_back(i, score[static_cast<size_t>(i)]);
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  if (max_results > 0 && static_cast<int>(out.size()) > max_results) out.resize(static_cast<size_t>(max_results));
  return out;
}

}  // namespace inspectmap::place
