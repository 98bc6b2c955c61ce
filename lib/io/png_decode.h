// A fast decoder for the PNG layouts that recorded runs use, with the output of
// cv::imdecode.
//
// Decoding PNGs took a third of the CPU time of an RGB-D run (TUM layout: a 640x480
// colour and a 16-bit depth PNG per frame at 30 Hz), most of it in zlib's inflate.
// This decoder inflates the image data with libdeflate (Debian's libdeflate-dev, which
// OpenCV's TIFF support already pulls in), about twice as fast as zlib, and undoes the
// PNG row filters itself. It is written here because no Debian library offers a faster
// PNG decoder; it covers only the common layouts and leaves the rest to OpenCV:
//   - non-interlaced, 8-bit grey, RGB and RGBA, and 16-bit grey;
//   - no palette, no tRNS and no eXIf chunk;
//   - CRCs of the critical chunks and the zlib checksum verified.
// Anything else, and any damage, returns std::nullopt: the caller then decodes with
// cv::imdecode, which gives the same image or the same error as before. Where it does
// decode, the result is byte-identical to cv::imdecode with the matching flag
// (tested on every layout and filter type).
#pragma once

#include <cstdint>
#include <optional>
#include <opencv2/core.hpp>
#include <vector>

namespace inspectmap {

enum class PngTarget {
  kGray,       // cv::IMREAD_GRAYSCALE: only grey 8-bit files take the fast path
  kColor,      // cv::IMREAD_COLOR: BGR 8-bit from grey, RGB or RGBA 8-bit
  kUnchanged,  // cv::IMREAD_UNCHANGED: grey 8/16-bit, BGR, BGRA
};

std::optional<cv::Mat> DecodePngFast(const std::vector<uchar>& bytes, PngTarget target);

}  // namespace inspectmap
