#include "io/png_decode.h"

#include <libdeflate.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include <cstdlib>
#include <cstring>
#include <memory>

namespace inspectmap {

namespace {

uint32_t Be32(const uchar* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

struct DecompressorDeleter {
  void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
};

// One decompressor per thread (it is not thread-safe, and costs an allocation).
libdeflate_decompressor* ThreadDecompressor() {
  thread_local std::unique_ptr<libdeflate_decompressor, DecompressorDeleter> d(
      libdeflate_alloc_decompressor());
  return d.get();
}

inline int Paeth(int a, int b, int c) {
  // Branch-free form of the PNG predictor (a if pa <= pb, pc; else b if pb <= pc; else c).
  const int pa = std::abs(b - c), pb = std::abs(a - c), pc = std::abs(a + b - 2 * c);
  const int ab = pb < pa ? b : a;
  return pc < std::min(pa, pb) ? c : ab;
}

// Undoes one row's filter in place; `prev` is the previous unfiltered row (zeros for the
// first), `n` a multiple of BPP. The left neighbours stay in registers: a loop that reads
// back the byte it stored BPP bytes earlier stalls on every pixel. Returns false for an
// unknown filter type.
template <int BPP>
bool Unfilter(int type, uchar* row, const uchar* prev, size_t n) {
  int a[BPP] = {}, c[BPP] = {};
  switch (type) {
    case 0:
      return true;
    case 1:
      for (size_t i = 0; i < n; i += BPP)
#pragma GCC unroll 4
        for (int k = 0; k < BPP; ++k) row[i + k] = static_cast<uchar>(a[k] = (row[i + k] + a[k]) & 0xFF);
      return true;
    case 2:
      for (size_t i = 0; i < n; ++i) row[i] = static_cast<uchar>(row[i] + prev[i]);
      return true;
    case 3:
      for (size_t i = 0; i < n; i += BPP)
#pragma GCC unroll 4
        for (int k = 0; k < BPP; ++k)
          row[i + k] = static_cast<uchar>(a[k] = (row[i + k] + ((a[k] + prev[i + k]) >> 1)) & 0xFF);
      return true;
    case 4:
      for (size_t i = 0; i < n; i += BPP)
#pragma GCC unroll 4
        for (int k = 0; k < BPP; ++k) {
          const int b = prev[i + k];
          row[i + k] = static_cast<uchar>(a[k] = (row[i + k] + Paeth(a[k], b, c[k])) & 0xFF);
          c[k] = b;
        }
      return true;
    default:
      return false;
  }
}

bool UnfilterRow(int type, uchar* row, const uchar* prev, size_t n, int bpp) {
  switch (bpp) {
    case 1:
      return Unfilter<1>(type, row, prev, n);
    case 2:
      return Unfilter<2>(type, row, prev, n);
    case 3:
      return Unfilter<3>(type, row, prev, n);
    default:
      return Unfilter<4>(type, row, prev, n);
  }
}

}  // namespace

std::optional<cv::Mat> DecodePngFast(const std::vector<uchar>& bytes, PngTarget target) {
  static const uchar kSig[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (bytes.size() < 8 + 25 || std::memcmp(bytes.data(), kSig, 8) != 0) return std::nullopt;
  // Walk the chunks: IHDR first, the IDATs collected, IEND last.
  uint32_t width = 0, height = 0;
  int bit_depth = 0, colour = -1;
  std::vector<uchar> idat;
  idat.reserve(bytes.size());
  const size_t size = bytes.size();
  size_t pos = 8;
  bool seen_header = false, seen_end = false;
  while (pos + 12 <= size) {
    const uint32_t length = Be32(&bytes[pos]);
    if (length > size - pos - 12) return std::nullopt;
    const uchar* type = &bytes[pos + 4];
    const uchar* data = type + 4;
    const bool critical = !(type[0] & 0x20);
    if (critical &&
        libdeflate_crc32(0, type, length + 4) != Be32(data + length))
      return std::nullopt;
    if (!seen_header) {
      if (std::memcmp(type, "IHDR", 4) != 0 || length != 13) return std::nullopt;
      width = Be32(data);
      height = Be32(data + 4);
      bit_depth = data[8];
      colour = data[9];
      if (data[10] != 0 || data[11] != 0 || data[12] != 0) return std::nullopt;  // interlaced or unknown
      seen_header = true;
    } else if (std::memcmp(type, "IDAT", 4) == 0) {
      idat.insert(idat.end(), data, data + length);
    } else if (std::memcmp(type, "IEND", 4) == 0) {
      seen_end = true;
      break;
    } else if (critical || std::memcmp(type, "tRNS", 4) == 0 || std::memcmp(type, "eXIf", 4) == 0) {
      return std::nullopt;  // a palette, transparency or orientation: OpenCV's business
    }
    pos += 12 + length;
  }
  if (!seen_end || idat.empty() || width == 0 || height == 0 || width > (1u << 16) || height > (1u << 16))
    return std::nullopt;
  int channels = 0;
  if (colour == 0 && (bit_depth == 8 || bit_depth == 16))
    channels = 1;
  else if (colour == 2 && bit_depth == 8)
    channels = 3;
  else if (colour == 6 && bit_depth == 8)
    channels = 4;
  else
    return std::nullopt;
  if (bit_depth == 16 && target != PngTarget::kUnchanged) return std::nullopt;
  if (channels > 1 && target == PngTarget::kGray) return std::nullopt;  // libpng's own grey weights

  const int bpp = channels * bit_depth / 8;
  const size_t row_bytes = size_t{width} * bpp;
  const size_t stride = row_bytes + 1;
  // Not zero-filled: the inflater writes every byte or the image is declined.
  std::unique_ptr<uchar[]> raw(new uchar[stride * height]);
  size_t produced = 0;
  if (libdeflate_zlib_decompress(ThreadDecompressor(), idat.data(), idat.size(), raw.get(), stride * height,
                                 &produced) != LIBDEFLATE_SUCCESS ||
      produced != stride * height)
    return std::nullopt;
  std::vector<uchar> zeros(row_bytes, 0);
  for (uint32_t y = 0; y < height; ++y) {
    uchar* row = &raw[y * stride];
    const uchar* prev = y == 0 ? zeros.data() : row - stride + 1;
    if (!UnfilterRow(row[0], row + 1, prev, row_bytes, bpp)) return std::nullopt;
  }

  // The pixels in PNG order (RGB, big-endian samples), a view into the inflated rows.
  const int rows = static_cast<int>(height), cols = static_cast<int>(width);
  const cv::Mat png(rows, cols, CV_8UC(bpp), raw.get() + 1, stride);
  cv::Mat out;
  if (bit_depth == 16) {
    out.create(rows, cols, CV_16UC1);
    for (int y = 0; y < rows; ++y) {
      const uchar* src = png.ptr(y);
      uint16_t* dst = out.ptr<uint16_t>(y);
      for (int x = 0; x < cols; ++x) dst[x] = static_cast<uint16_t>((src[2 * x] << 8) | src[2 * x + 1]);
    }
  } else if (channels == 1) {
    if (target == PngTarget::kColor)
      cv::cvtColor(png, out, cv::COLOR_GRAY2BGR);
    else
      png.copyTo(out);
  } else if (channels == 3) {
    cv::cvtColor(png, out, cv::COLOR_RGB2BGR);
  } else {
    cv::cvtColor(png, out, target == PngTarget::kUnchanged ? cv::COLOR_RGBA2BGRA : cv::COLOR_RGBA2BGR);
  }
  return out;
}

}  // namespace inspectmap
