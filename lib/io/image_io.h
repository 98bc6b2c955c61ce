// On-demand image loading with clear errors. Includes OpenCV core: include only
// from code that already uses OpenCV.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <utility>

namespace inspectmap {

enum class ImageLoadMode {
  kGray,       // 8-bit single channel
  kColor,      // 8-bit BGR
  kUnchanged,  // as stored (16-bit depth PNGs stay 16-bit)
};

// Loads an image. Throws InputError naming the file if it is missing, unreadable,
// truncated or empty.
cv::Mat LoadImage(const std::filesystem::path& path, ImageLoadMode mode);

// Loads a 16-bit depth PNG and converts to metres (CV_32F) by dividing by
// `depth_factor` (5000 for TUM); zero stays zero (no measurement). Throws
// InputError if the file is not single-channel 16-bit.
cv::Mat LoadDepthMetres(const std::filesystem::path& path, double depth_factor);

// Width and height read from a PNG's header (or by decoding other formats).
// Throws InputError for an unreadable file.
std::pair<int, int> ReadImageSize(const std::filesystem::path& path);

}  // namespace inspectmap
