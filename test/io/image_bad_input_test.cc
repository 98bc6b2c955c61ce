// Bad images (lib/io/image_io.h and the trackers that load them), one named test per
// case: a valid image is written in a TempDir and loads, then it is replaced by a bad
// one, and loading must throw an InputError whose what() starts with "FILE: " (images
// have no line) and says what is wrong.
//
// image_io itself knows nothing of the calibration, so "an image whose size differs
// from the calibration" is checked where the images meet the camera model: the
// keyframe tracker (lib/slam, inspectmap track) and the OpenCV RGB-D baseline.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "baselines/opencv_rgbd_odometry.h"
#include "io/dataset.h"
#include "io/image_io.h"
#include "sensors/camera.h"
#include "slam/keyframe_tracker.h"
#include "slam/slam_options.h"
#include "support/bad_input.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

namespace fs = std::filesystem;
using test::WriteText;

// The camera of every case: 160x120 (large enough for the RGB-D baseline's pyramid).
constexpr int kWidth = 160;
constexpr int kHeight = 120;

// A textured image (fixed seed) so that trackers find features in it.
cv::Mat Texture(int type, int width = kWidth, int height = kHeight) {
  cv::Mat m(height, width, type);
  cv::RNG rng(7);
  if (CV_MAT_DEPTH(type) == CV_16U)
    rng.fill(m, cv::RNG::UNIFORM, 1000, 20000);
  else
    rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

void Write(const fs::path& path, const cv::Mat& image) {
  fs::create_directories(path.parent_path());
  ASSERT_TRUE(cv::imwrite(path.string(), image)) << path;
}

// Keeps the first `keep` bytes of `path` (keep < 0: all but the last -keep bytes).
void Truncate(const fs::path& path, std::intmax_t keep) {
  const auto size = static_cast<std::intmax_t>(fs::file_size(path));
  fs::resize_file(path, static_cast<std::uintmax_t>(keep >= 0 ? keep : size + keep));
}

// ---- How a case loads its file -----------------------------------------------

enum class Load {
  kGray,           // LoadImage(kGray)
  kColor,          // LoadImage(kColor)
  kDepth,          // LoadDepthMetres(5000)
  kSize,           // ReadImageSize
  kTrackerColour,  // KeyframeTracker (RGB-D) Process: the colour image, valid_depth.png
  kTrackerDepth,   // KeyframeTracker (RGB-D) Process: valid_rgb.png, the depth image
  kTrackerMono,    // KeyframeTracker (mono) Process: the grey image
  kRgbdBaseline,   // RunOpenCvRgbdOdometry over a TUM folder whose rgb/1.png is the file
};

void RunTracker(const fs::path& image, DepthSource source, const fs::path& depth) {
  const auto camera =
      MakeCameraModel(CameraModelType::kPinhole, kWidth, kHeight, 100, 100, 79.5, 59.5);
  TrackerSetup setup;
  setup.source = source;
  KeyframeTracker tracker(*camera, SlamOptions{}, setup);
  TrackerInput in;
  in.index = 0;
  in.t_ns = 1000000000;
  in.image_path = image.string();
  in.image =
      LoadImage(image, source == DepthSource::kMono ? ImageLoadMode::kGray : ImageLoadMode::kColor);
  if (source == DepthSource::kDepthImage) {
    in.depth_path = depth.string();
    in.depth_m = LoadDepthMetres(depth, 5000);
  }
  tracker.Process(in);
}

// TUM folder for the RGB-D baseline: rgb/1.png, rgb/2.png, rgb/3.png (1.png is the case's
// file), depth/ beside them, and a calibration.yaml of kWidth x kHeight.
void MakeTum(const fs::path& root) {
  WriteText(root / "calibration.yaml",
            "cameras:\n  - name: rgb\n    model: pinhole\n    width: " + std::to_string(kWidth) +
                "\n    height: " + std::to_string(kHeight) +
                "\n    intrinsics: [100, 100, 79.5, 59.5]\ndepth:\n  depth_factor: 5000\n");
  std::string rgb = "# rgb\n", depth = "# depth\n";
  for (int i = 1; i <= 3; ++i) {
    const std::string t = std::to_string(i) + ".000000";
    rgb += t + " rgb/" + std::to_string(i) + ".png\n";
    depth += t + " depth/" + std::to_string(i) + ".png\n";
    if (i > 1) Write(root / "rgb" / (std::to_string(i) + ".png"), Texture(CV_8UC3));
    Write(root / "depth" / (std::to_string(i) + ".png"), Texture(CV_16UC1));
  }
  WriteText(root / "rgb.txt", rgb);
  WriteText(root / "depth.txt", depth);
}

void RunLoad(Load load, const fs::path& file) {
  switch (load) {
    case Load::kGray:
      LoadImage(file, ImageLoadMode::kGray);
      break;
    case Load::kColor:
      LoadImage(file, ImageLoadMode::kColor);
      break;
    case Load::kDepth:
      LoadDepthMetres(file, 5000);
      break;
    case Load::kSize:
      ReadImageSize(file);
      break;
    case Load::kTrackerColour:
      RunTracker(file, DepthSource::kDepthImage, file.parent_path() / "valid_depth.png");
      break;
    case Load::kTrackerDepth:
      RunTracker(file.parent_path() / "valid_rgb.png", DepthSource::kDepthImage, file);
      break;
    case Load::kTrackerMono:
      RunTracker(file, DepthSource::kMono, "");
      break;
    case Load::kRgbdBaseline: {
      const auto dataset = OpenDataset(file.parent_path().parent_path());
      RunOpenCvRgbdOdometry(*dataset, OpenCvRgbdOdometryOptions{}, 0.02);
      break;
    }
  }
}

// ---- The cases ------------------------------------------------------------------

struct Case {
  Case(std::string name, std::string file, Load load, std::function<void(const fs::path&)> valid,
       std::function<void(const fs::path&)> mutate, std::string phrase)
      : name(std::move(name)),
        file(std::move(file)),
        load(load),
        valid(std::move(valid)),
        mutate(std::move(mutate)),
        phrase(std::move(phrase)) {}
  std::string name;
  std::string file;  // relative to the TempDir; the file the error must name
  Load load;
  std::function<void(const fs::path&)> valid;   // writes the valid image at the path
  std::function<void(const fs::path&)> mutate;  // breaks it
  std::string phrase;                           // what the message must say
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

using Action = std::function<void(const fs::path&)>;

Action Image(int type, int width = kWidth, int height = kHeight) {
  return [=](const fs::path& p) { Write(p, Texture(type, width, height)); };
}
Action Empty() {
  return [](const fs::path& p) { WriteText(p, ""); };
}
Action KeepBytes(std::intmax_t keep) {
  return [=](const fs::path& p) { Truncate(p, keep); };
}

std::vector<Case> Cases() {
  std::vector<Case> c;
  // -- zero-byte files --
  c.emplace_back("PngZeroBytesGray", "img.png", Load::kGray, Image(CV_8UC1), Empty(),
                 "image file is empty");
  c.emplace_back("PngZeroBytesColor", "img.png", Load::kColor, Image(CV_8UC3), Empty(),
                 "image file is empty");
  c.emplace_back("JpegZeroBytes", "img.jpg", Load::kGray, Image(CV_8UC1), Empty(),
                 "image file is empty");
  c.emplace_back("PgmZeroBytes", "img.pgm", Load::kGray, Image(CV_8UC1), Empty(),
                 "image file is empty");
  c.emplace_back("DepthPngZeroBytes", "depth.png", Load::kDepth, Image(CV_16UC1), Empty(),
                 "image file is empty");
  c.emplace_back("ReadImageSizeZeroBytes", "img.png", Load::kSize, Image(CV_8UC1), Empty(),
                 "image file is empty");

  // -- depth images that are not 16-bit single channel --
  c.emplace_back("DepthPng8BitGrey", "depth.png", Load::kDepth, Image(CV_16UC1), Image(CV_8UC1),
                 "depth image must be 16-bit single channel");
  c.emplace_back("DepthPng8BitColour", "depth.png", Load::kDepth, Image(CV_16UC1), Image(CV_8UC3),
                 "depth image must be 16-bit single channel");
  c.emplace_back("DepthPng16BitThreeChannels", "depth.png", Load::kDepth, Image(CV_16UC1),
                 Image(CV_16UC3), "depth image must be 16-bit single channel");
  c.emplace_back("DepthPgm8Bit", "depth.pgm", Load::kDepth, Image(CV_16UC1), Image(CV_8UC1),
                 "depth image must be 16-bit single channel");

  // -- truncated JPEG / PGM (truncated PNG: test/io/dataset_test.cc) --
  c.emplace_back("JpegTruncatedInHeader", "img.jpg", Load::kGray, Image(CV_8UC1), KeepBytes(100),
                 "truncated JPEG");
  c.emplace_back(
      "JpegTruncatedInScan", "img.jpg", Load::kGray, Image(CV_8UC1), KeepBytes(-2000),
      "truncated JPEG");
  c.emplace_back("JpegWithoutEndMarker", "img.jpg", Load::kColor, Image(CV_8UC3), KeepBytes(-2),
                 "truncated JPEG");
  c.emplace_back("PgmTruncatedInHeader", "img.pgm", Load::kGray, Image(CV_8UC1), KeepBytes(6),
                 "unreadable or corrupt image");
  c.emplace_back("PgmTruncatedInPixels", "img.pgm", Load::kGray, Image(CV_8UC1),
                 KeepBytes(-kWidth * kHeight / 2), "unreadable or corrupt image");
  c.emplace_back("Pgm16BitDepthTruncatedInPixels", "depth.pgm", Load::kDepth, Image(CV_16UC1),
                 KeepBytes(-kWidth * kHeight), "unreadable or corrupt image");

  // -- an image whose size is not the calibration's --
  // The tracker checks the depth image (and a stereo right image) against the camera:
  c.emplace_back("TrackerDepthImageOtherSize", "depth.png", Load::kTrackerDepth, Image(CV_16UC1),
                 Image(CV_16UC1, kWidth / 2, kHeight / 2),
                 "depth image is 80x60, the camera 160x120");
  // ... but not the colour / grey image itself:
  c.emplace_back("TrackerColourImageSmallerThanCamera", "rgb.png", Load::kTrackerColour,
                 Image(CV_8UC3), Image(CV_8UC3, kWidth / 2, kHeight / 2),
                 "image is 80x60, the camera 160x120");
  c.emplace_back("TrackerGreyImageLargerThanCamera", "grey.png", Load::kTrackerMono, Image(CV_8UC1),
                 Image(CV_8UC1, kWidth * 2, kHeight * 2), "image is 320x240, the camera 160x120");
  // The OpenCV RGB-D baseline checks the colour image against the calibration:
  c.emplace_back("RgbdBaselineColourImageOtherSize", "tum/rgb/1.png", Load::kRgbdBaseline,
                 Image(CV_8UC3), Image(CV_8UC3, kWidth / 2, kHeight / 2),
                 "image is 80x60, the calibration says 160x120");
  return c;
}

class ImageBadInput : public ::testing::TestWithParam<Case> {};

TEST_P(ImageBadInput, ThrowsInputErrorNamingFileAndProblem) {
  const Case& c = GetParam();
  test::TempDir dir;
  const fs::path file = dir / c.file;
  // The partner files a case needs besides its own.
  if (c.load == Load::kRgbdBaseline) MakeTum(file.parent_path().parent_path());
  if (c.load == Load::kTrackerColour) Write(dir / "valid_depth.png", Texture(CV_16UC1));
  if (c.load == Load::kTrackerDepth) Write(dir / "valid_rgb.png", Texture(CV_8UC3));
  c.valid(file);
  if (HasFatalFailure()) return;
  // The valid image loads: the error below comes from the one change.
  ASSERT_NO_THROW(RunLoad(c.load, file)) << "the valid " << c.file;
  c.mutate(file);
  if (HasFatalFailure()) return;
  test::ExpectInputError([&] { RunLoad(c.load, file); }, file.string(), 0, c.phrase, dir.path());
}

INSTANTIATE_TEST_SUITE_P(Images, ImageBadInput, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return info.param.name;
                         });

}  // namespace
}  // namespace inspectmap
