// The fast PNG decoder must give cv::imdecode's bytes for every layout it takes, and
// decline (std::nullopt) everything else so that OpenCV decodes it.
#include "io/png_decode.h"
#include "support/test_support.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>

namespace inspectmap {
namespace {

int Flag(PngTarget t) {
  return t == PngTarget::kGray ? cv::IMREAD_GRAYSCALE : t == PngTarget::kColor ? cv::IMREAD_COLOR
                                                                                  : cv::IMREAD_UNCHANGED;
}

// Expects the fast path to decode `bytes` exactly as OpenCV does, or (when `decodes` is
// false) to decline.
void ExpectLikeOpenCv(const std::vector<uchar>& bytes, PngTarget target, bool decodes, const std::string& what) {
  const std::optional<cv::Mat> fast = DecodePngFast(bytes, target);
  if (!decodes) {
    EXPECT_FALSE(fast.has_value()) << what;
    return;
  }
  ASSERT_TRUE(fast.has_value()) << what;
  const cv::Mat ref = cv::imdecode(bytes, Flag(target));
  ASSERT_FALSE(ref.empty()) << what;
  ASSERT_EQ(fast->type(), ref.type()) << what;
  ASSERT_EQ(fast->size(), ref.size()) << what;
  EXPECT_EQ(cv::norm(*fast, ref, cv::NORM_INF), 0.0) << what;
}

// Textured test content: smooth gradients plus noise, so every filter type pays off
// somewhere and the encoder's adaptive choice mixes them.
cv::Mat Pattern(int rows, int cols, int type, uint32_t seed) {
  cv::Mat m(rows, cols, type);
  std::mt19937 rng(seed);
  const int cn = m.channels();
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x)
      for (int c = 0; c < cn; ++c) {
        const int v = (x * (c + 1) + y * 3 + static_cast<int>(rng() % 7)) + (x / 16 + y / 16) % 2 * 40;
        if (m.depth() == CV_16U)
          m.ptr<uint16_t>(y)[x * cn + c] = static_cast<uint16_t>(v * 97 + (rng() % 300));
        else
          m.ptr<uchar>(y)[x * cn + c] = static_cast<uchar>(v);
      }
  return m;
}

std::vector<uchar> Encode(const cv::Mat& m, int level) {
  std::vector<uchar> out;
  EXPECT_TRUE(cv::imencode(".png", m, out, {cv::IMWRITE_PNG_COMPRESSION, level}));
  return out;
}

TEST(PngDecode, OpenCvWrittenFilesOfEveryLayoutDecodeIdentically) {
  for (int level : {0, 1, 6, 9})
    for (int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1}) {
      const cv::Mat m = Pattern(37, 53, type, 7u + static_cast<uint32_t>(level));
      const std::vector<uchar> png = Encode(m, level);
      const std::string what = "type " + std::to_string(type) + " level " + std::to_string(level);
      const bool grey8 = type == CV_8UC1, grey16 = type == CV_16UC1;
      ExpectLikeOpenCv(png, PngTarget::kUnchanged, true, what + " unchanged");
      ExpectLikeOpenCv(png, PngTarget::kColor, !grey16, what + " colour");
      ExpectLikeOpenCv(png, PngTarget::kGray, grey8, what + " grey");
    }
}

// A PNG built by hand: IHDR, the rows with the given filter bytes split over several
// IDAT chunks, IEND.
void Chunk(std::vector<uchar>* out, const char* type, const std::vector<uchar>& data) {
  const auto put32 = [&](uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) out->push_back(static_cast<uchar>(v >> s));
  };
  put32(static_cast<uint32_t>(data.size()));
  std::vector<uchar> body(type, type + 4);
  body.insert(body.end(), data.begin(), data.end());
  out->insert(out->end(), body.begin(), body.end());
  put32(static_cast<uint32_t>(crc32(0, body.data(), static_cast<uInt>(body.size()))));
}

std::vector<uchar> HandMadePng(int width, int height, int bit_depth, int colour, int interlace,
                               const std::vector<uchar>& filtered_rows, size_t idat_size) {
  std::vector<uchar> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<uchar> ihdr(13, 0);
  for (int i = 0; i < 4; ++i) {
    ihdr[i] = static_cast<uchar>(width >> (24 - 8 * i));
    ihdr[4 + i] = static_cast<uchar>(height >> (24 - 8 * i));
  }
  ihdr[8] = static_cast<uchar>(bit_depth);
  ihdr[9] = static_cast<uchar>(colour);
  ihdr[12] = static_cast<uchar>(interlace);
  Chunk(&out, "IHDR", ihdr);
  uLongf size = compressBound(static_cast<uLong>(filtered_rows.size()));
  std::vector<uchar> z(size);
  EXPECT_EQ(compress2(z.data(), &size, filtered_rows.data(), static_cast<uLong>(filtered_rows.size()), 6), Z_OK);
  z.resize(size);
  for (size_t at = 0; at < z.size(); at += idat_size)
    Chunk(&out, "IDAT", std::vector<uchar>(z.begin() + at, z.begin() + std::min(z.size(), at + idat_size)));
  Chunk(&out, "IEND", {});
  return out;
}

// Random row bytes behind each filter type in turn (0 none .. 4 Paeth); whatever the
// bytes, both decoders must reconstruct the same pixels.
std::vector<uchar> FilteredRows(int width, int height, int bpp, int first_filter) {
  std::mt19937 rng(11);
  std::vector<uchar> rows;
  for (int y = 0; y < height; ++y) {
    rows.push_back(static_cast<uchar>((first_filter + y) % 5));
    for (int i = 0; i < width * bpp; ++i) rows.push_back(static_cast<uchar>(rng() % 256));
  }
  return rows;
}

TEST(PngDecode, EveryFilterTypeOnEveryLayoutDecodesIdentically) {
  struct Layout {
    int depth, colour, bpp;
  };
  for (const Layout& l : {Layout{8, 0, 1}, Layout{16, 0, 2}, Layout{8, 2, 3}, Layout{8, 6, 4}})
    for (int first = 0; first < 5; ++first) {
      const std::vector<uchar> png = HandMadePng(29, 11, l.depth, l.colour, 0, FilteredRows(29, 11, l.bpp, first), 97);
      const std::string what = "depth " + std::to_string(l.depth) + " colour " + std::to_string(l.colour) +
                               " first filter " + std::to_string(first);
      ExpectLikeOpenCv(png, PngTarget::kUnchanged, true, what);
      if (l.depth == 8) ExpectLikeOpenCv(png, PngTarget::kColor, true, what + " colour");
    }
}

TEST(PngDecode, DeclinesWhatOpenCvShouldDecode) {
  const std::vector<uchar> rows = FilteredRows(8, 8, 1, 0);
  // Interlaced, palette, 1-bit grey, 16-bit RGB, grey with alpha.
  EXPECT_FALSE(DecodePngFast(HandMadePng(8, 8, 8, 0, 1, rows, 1000), PngTarget::kUnchanged));
  EXPECT_FALSE(DecodePngFast(HandMadePng(8, 8, 8, 3, 0, rows, 1000), PngTarget::kUnchanged));
  EXPECT_FALSE(DecodePngFast(HandMadePng(8, 8, 1, 0, 0, rows, 1000), PngTarget::kUnchanged));
  EXPECT_FALSE(DecodePngFast(HandMadePng(8, 8, 16, 2, 0, FilteredRows(8, 8, 6, 0), 1000), PngTarget::kUnchanged));
  EXPECT_FALSE(DecodePngFast(HandMadePng(8, 8, 8, 4, 0, FilteredRows(8, 8, 2, 0), 1000), PngTarget::kUnchanged));
  // RGB read as grey uses libpng's own weights: OpenCV's job.
  const std::vector<uchar> rgb = Encode(Pattern(9, 9, CV_8UC3, 1), 3);
  EXPECT_FALSE(DecodePngFast(rgb, PngTarget::kGray));
  // A tRNS chunk (transparency) before the image data.
  std::vector<uchar> with_trns(rgb.begin(), rgb.begin() + 33);
  Chunk(&with_trns, "tRNS", {0, 1, 0, 2, 0, 3});
  with_trns.insert(with_trns.end(), rgb.begin() + 33, rgb.end());
  EXPECT_TRUE(DecodePngFast(rgb, PngTarget::kColor).has_value());
  EXPECT_FALSE(DecodePngFast(with_trns, PngTarget::kColor));
}

TEST(PngDecode, DeclinesDamagedFiles) {
  const std::vector<uchar> good = HandMadePng(16, 16, 8, 0, 0, FilteredRows(16, 16, 1, 2), 50);
  ASSERT_TRUE(DecodePngFast(good, PngTarget::kUnchanged).has_value());
  // A flipped bit in the image data (its chunk's CRC no longer matches).
  std::vector<uchar> bad = good;
  bad[33 + 8 + 5] ^= 0x10;
  EXPECT_FALSE(DecodePngFast(bad, PngTarget::kUnchanged));
  // Truncated: no IEND.
  EXPECT_FALSE(DecodePngFast(std::vector<uchar>(good.begin(), good.end() - 12), PngTarget::kUnchanged));
  EXPECT_FALSE(DecodePngFast(std::vector<uchar>(good.begin(), good.begin() + good.size() / 2), PngTarget::kUnchanged));
  // An unknown filter type (5) in the rows.
  std::vector<uchar> rows = FilteredRows(16, 16, 1, 0);
  rows[17 * 3] = 5;
  EXPECT_FALSE(DecodePngFast(HandMadePng(16, 16, 8, 0, 0, rows, 50), PngTarget::kUnchanged));
  // Too few rows in the image data.
  rows = FilteredRows(16, 15, 1, 0);
  EXPECT_FALSE(DecodePngFast(HandMadePng(16, 16, 8, 0, 0, rows, 50), PngTarget::kUnchanged));
  // Not a PNG at all.
  EXPECT_FALSE(DecodePngFast(std::vector<uchar>(100, 7), PngTarget::kUnchanged));
}

std::vector<uchar> ReadFile(const std::filesystem::path& p) {
  const std::string text = test::ReadText(p);
  return {text.begin(), text.end()};
}

// The recordings themselves: TUM colour and 16-bit depth, EuRoC grey.
TEST(PngDecode, RealRecordingsDecodeIdentically) {
  IM_REQUIRE_SHARED_DATA("tum/rgbd_dataset_freiburg1_xyz");
  IM_REQUIRE_SHARED_DATA("euroc/V1_01_easy_first95/mav0/cam0/data");
  const std::filesystem::path tum = test::SharedDataDir() / "tum/rgbd_dataset_freiburg1_xyz";
  const std::filesystem::path euroc = test::SharedDataDir() / "euroc/V1_01_easy_first95/mav0/cam0/data";
  int files = 0;
  for (const char* sub : {"rgb", "depth"}) {
    int n = 0;
    for (const auto& e : std::filesystem::directory_iterator(tum / sub)) {
      if (n++ == 4) break;
      const std::vector<uchar> bytes = ReadFile(e.path());
      ExpectLikeOpenCv(bytes, PngTarget::kUnchanged, true, e.path().string());
      if (std::string(sub) == "rgb") ExpectLikeOpenCv(bytes, PngTarget::kColor, true, e.path().string());
      ++files;
    }
  }
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(euroc)) {
    if (n++ == 4) break;
    const std::vector<uchar> bytes = ReadFile(e.path());
    ExpectLikeOpenCv(bytes, PngTarget::kGray, true, e.path().string());
    ExpectLikeOpenCv(bytes, PngTarget::kColor, true, e.path().string());
    ++files;
  }
  EXPECT_EQ(files, 12);
}

}  // namespace
}  // namespace inspectmap
