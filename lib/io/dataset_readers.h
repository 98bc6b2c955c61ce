// Internal: the per-layout readers behind OpenDataset() and the index parsers
// they share. Not part of the public io API.
#pragma once

#include <filesystem>
#include <memory>

#include "io/dataset.h"

namespace inspectmap::internal {

std::unique_ptr<Dataset> ReadEuroc(const std::filesystem::path& root, const DatasetOptions& options,
                                   bool inspection);
std::unique_ptr<Dataset> ReadTum(const std::filesystem::path& root, const DatasetOptions& options);
std::unique_ptr<Dataset> ReadKitti(const std::filesystem::path& root, const DatasetOptions& options);

// EuRoC-style image index `data.csv` ("t_ns,filename") with images in `data_dir`.
ImageStream ReadAslImageIndex(const std::filesystem::path& csv, const std::filesystem::path& data_dir,
                              const std::string& name);
// EuRoC `imu0/data.csv`: t_ns, gyro xyz [rad/s], accel xyz [m/s^2].
std::vector<ImuSample> ReadAslImu(const std::filesystem::path& csv);
// Inspection-run `wheel0/data.csv`: t_ns, left, right.
std::vector<WheelSample> ReadAslWheel(const std::filesystem::path& csv);

// Throws InputError(file:line) unless t_ns > previous (strictly increasing).
void CheckIncreasing(const std::string& file, int64_t line, TimeNs previous, TimeNs t_ns,
                     bool first);

// The folder holding configuration presets (configs/ of the source tree, or
// $INSPECTMAP_CONFIG_DIR).
std::filesystem::path ConfigDir();

}  // namespace inspectmap::internal
