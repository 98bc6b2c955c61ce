// libFuzzer target: whole data-set folders (io/dataset.h OpenDataset) for the EuRoC,
// TUM and KITTI layouts. A small valid folder of each layout is written once; each
// input replaces one of its text files (the first byte picks which), then the folder
// is opened as the tools do, its streams associated and its summary taken.
#include <opencv2/imgcodecs.hpp>

#include "fuzz_support.h"
#include "io/dataset.h"

namespace {

using inspectmap::fuzz::Scratch;
namespace fs = std::filesystem;

// The text files of the templates (relative to Scratch()) with their valid content.
const std::vector<std::pair<std::string, std::string>>& TemplateFiles() {
  static const std::vector<std::pair<std::string, std::string>> files = {
      {"rgbd_dataset_freiburg1_fuzz/rgb.txt", "# color images\n1305031102.175304 rgb/1.png\n1305031102.211214 rgb/2.png\n"},
      {"rgbd_dataset_freiburg1_fuzz/depth.txt",
       "# depth maps\n1305031102.160407 depth/1.png\n1305031102.194330 depth/2.png\n"},
      {"rgbd_dataset_freiburg1_fuzz/groundtruth.txt",
       "# ground truth\n1305031102.1758 1.3405 0.6266 1.6575 0.6574 0.6126 -0.2949 -0.3248\n"
       "1305031102.2158 1.3303 0.6256 1.6464 0.6579 0.6161 -0.2932 -0.3189\n"},
      {"euroc/mav0/cam0/data.csv", "#timestamp [ns],filename\n1403715273262142976,1.png\n1403715273312143104,2.png\n"},
      {"euroc/mav0/cam0/sensor.yaml",
       "%YAML:1.0\nsensor_type: camera\nT_BS:\n  cols: 4\n  rows: 4\n  data: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n"
       "rate_hz: 20\nresolution: [8, 8]\ncamera_model: pinhole\nintrinsics: [10, 10, 4, 4]\n"
       "distortion_model: radial-tangential\ndistortion_coefficients: [0, 0, 0, 0]\n"},
      {"euroc/mav0/imu0/data.csv",
       "#timestamp [ns],w_x,w_y,w_z,a_x,a_y,a_z\n1403715273262142976,0,0,0,0,0,9.81\n"
       "1403715273267142912,0,0,0,0,0,9.81\n1403715273312143104,0,0,0,0,0,9.81\n"},
      {"euroc/mav0/imu0/sensor.yaml",
       "%YAML:1.0\nsensor_type: imu\nT_BS:\n  cols: 4\n  rows: 4\n  data: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n"
       "rate_hz: 200\ngyroscope_noise_density: 1.7e-4\ngyroscope_random_walk: 1.9e-5\n"
       "accelerometer_noise_density: 2.0e-3\naccelerometer_random_walk: 3.0e-3\n"},
      {"euroc/mav0/state_groundtruth_estimate0/data.csv",
       "#timestamp,p_x,p_y,p_z,q_w,q_x,q_y,q_z\n1403715273262142976,0,0,0,1,0,0,0\n"
       "1403715273312143104,0.01,0,0,1,0,0,0\n"},
      {"kitti/times.txt", "0.000000e+00\n1.038752e-01\n"},
      {"kitti/calib.txt",
       "P0: 10 0 4 0 0 10 4 0 0 0 1 0\nP1: 10 0 4 -5 0 10 4 0 0 0 1 0\nP2: 10 0 4 0 0 10 4 0 0 0 1 0\n"
       "P3: 10 0 4 0 0 10 4 0 0 0 1 0\n"},
  };
  return files;
}

void WriteTemplates() {
  for (const auto& [rel, text] : TemplateFiles())
    inspectmap::fuzz::WriteBytes(Scratch() / rel, reinterpret_cast<const uint8_t*>(text.data()), text.size());
}

void WriteImagesOnce() {
  static bool done = false;
  if (done) return;
  done = true;
  const cv::Mat grey(8, 8, CV_8UC1, cv::Scalar(128)), depth(8, 8, CV_16UC1, cv::Scalar(5000));
  const fs::path tum = Scratch() / "rgbd_dataset_freiburg1_fuzz";
  for (const char* f : {"1.png", "2.png"}) {
    fs::create_directories(tum / "rgb"), fs::create_directories(tum / "depth");
    fs::create_directories(Scratch() / "euroc/mav0/cam0/data");
    cv::imwrite((tum / "rgb" / f).string(), grey);
    cv::imwrite((tum / "depth" / f).string(), depth);
    cv::imwrite((Scratch() / "euroc/mav0/cam0/data" / f).string(), grey);
  }
  fs::create_directories(Scratch() / "kitti/image_0");
  for (const char* f : {"000000.png", "000001.png"}) cv::imwrite((Scratch() / "kitti/image_0" / f).string(), grey);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace inspectmap;
  if (size < 1) return 0;
  WriteImagesOnce();
  WriteTemplates();
  const auto& files = TemplateFiles();
  const std::string rel = files[data[0] % files.size()].first;
  fuzz::WriteBytes(Scratch() / rel, data + 1, size - 1);
  const fs::path root = Scratch() / fs::path(rel).begin()->string();
  fuzz::ExpectCleanParse("dataset", [&] {
    DatasetOptions o;
    const auto d = OpenDataset(root, o);
    d->AssociateRgbd(o.rgbd_max_gap_s);
    d->start_ns(), d->end_ns();
  });
  return 0;
}
