#include "io/image_io.h"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <optional>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "io/png_decode.h"
#include "util/error.h"

namespace inspectmap {

namespace {

std::vector<uchar> ReadBytes(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path.string(), 0, "image file does not exist");
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(path.string(), 0, "cannot open image file");
  // One read of the whole file (a byte-wise stream iterator cost 4 % of an RGB-D run).
  const std::streamoff size = in.tellg();
  if (size < 0) throw InputError(path.string(), 0, "cannot read image file");
  std::vector<uchar> bytes(static_cast<size_t>(size));
  in.seekg(0);
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size))
    throw InputError(path.string(), 0, "cannot read image file");
  return bytes;
}

// A PNG must end with an IEND chunk; libpng decodes a truncated file silently
// into a partly black image on some versions, so check the trailer ourselves.
bool PngComplete(const std::vector<uchar>& bytes) {
  static const uchar kIend[] = {'I', 'E', 'N', 'D', 0xAE, 0x42, 0x60, 0x82};
  if (bytes.size() < 8 + 12) return false;
  return std::equal(std::begin(kIend), std::end(kIend), bytes.end() - 8);
}

// A JPEG ends with the EOI marker FF D9 (some writers pad a few bytes after it).
bool IsJpeg(const std::vector<uchar>& bytes) {
  return bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF;
}
bool JpegComplete(const std::vector<uchar>& bytes) {
  const size_t from = bytes.size() > 64 ? bytes.size() - 64 : 2;
  for (size_t i = bytes.size() - 1; i > from; --i)
    if (bytes[i - 1] == 0xFF && bytes[i] == 0xD9) return true;
  return false;
}

bool IsPng(const std::vector<uchar>& bytes) {
  static const uchar kSig[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  return bytes.size() >= 8 && std::equal(std::begin(kSig), std::end(kSig), bytes.begin());
}

}  // namespace

cv::Mat LoadImage(const std::filesystem::path& path, ImageLoadMode mode) {
  const std::vector<uchar> bytes = ReadBytes(path);
  if (bytes.empty()) throw InputError(path.string(), 0, "image file is empty");
  if (IsPng(bytes) && !PngComplete(bytes))
    throw InputError(path.string(), 0, "truncated PNG (no IEND chunk at the end)");
  if (IsJpeg(bytes) && !JpegComplete(bytes))
    throw InputError(path.string(), 0, "truncated JPEG (no end-of-image marker at the end)");
  const int flags = mode == ImageLoadMode::kGray    ? cv::IMREAD_GRAYSCALE
                    : mode == ImageLoadMode::kColor ? cv::IMREAD_COLOR
                                                    : cv::IMREAD_UNCHANGED;
  if (IsPng(bytes)) {
    const PngTarget target = mode == ImageLoadMode::kGray    ? PngTarget::kGray
                             : mode == ImageLoadMode::kColor ? PngTarget::kColor
                                                             : PngTarget::kUnchanged;
    if (std::optional<cv::Mat> fast = DecodePngFast(bytes, target)) return std::move(*fast);
  }
  cv::Mat image;
  try {
    image = cv::imdecode(bytes, flags);
  } catch (const cv::Exception& e) {
    throw InputError(path.string(), 0, std::string("cannot decode image: ") + e.what());
  }
  if (image.empty()) throw InputError(path.string(), 0, "unreadable or corrupt image");
  return image;
}

cv::Mat LoadDepthMetres(const std::filesystem::path& path, double depth_factor) {
  cv::Mat raw = LoadImage(path, ImageLoadMode::kUnchanged);
  if (raw.type() != CV_16UC1)
    throw InputError(path.string(), 0, "depth image must be 16-bit single channel");
  cv::Mat metres;
  raw.convertTo(metres, CV_32F, 1.0 / depth_factor);
  return metres;
}

std::pair<int, int> ReadImageSize(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, "cannot open image file");
  unsigned char header[24] = {};
  in.read(reinterpret_cast<char*>(header), sizeof(header));
  const std::vector<uchar> head(header, header + (in.gcount() > 0 ? in.gcount() : 0));
  if (head.size() == 24 && IsPng(head)) {
    const auto be32 = [&](int o) {
      return (header[o] << 24) | (header[o + 1] << 16) | (header[o + 2] << 8) | header[o + 3];
    };
    return {be32(16), be32(20)};
  }
  const cv::Mat image = LoadImage(path, ImageLoadMode::kUnchanged);
  return {image.cols, image.rows};
}

}  // namespace inspectmap
