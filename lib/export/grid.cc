#include "export/grid.h"

#include <octomap/OcTree.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "util/atomic_file.h"
#include "util/error.h"

namespace inspectmap {

bool OccupancyGrid::CellOf(const Eigen::Vector2d& p, int* x, int* y) const {
  const double fx = std::floor((p.x() - origin.x()) / resolution);
  const double fy = std::floor((p.y() - origin.y()) / resolution);
  if (fx < 0 || fy < 0 || fx >= width || fy >= height) return false;
  *x = static_cast<int>(fx);
  *y = static_cast<int>(fy);
  return true;
}

int64_t OccupancyGrid::Count(int8_t value) const {
  int64_t n = 0;
  for (int8_t c : cells) n += c == value;
  return n;
}

OccupancyGrid ProjectOctree(const octomap::OcTree& tree, const ExportOptions& options,
                            const std::vector<Eigen::Vector3d>& route_world) {
  const GridOptions& g = options.grid;
  const Eigen::Matrix3d R = MapFrameFromWorld(options.up_axis);
  OccupancyGrid grid;
  grid.resolution = g.resolution_m > 0 ? g.resolution_m : tree.getResolution();

  // Leaves overlapping the band, as map-frame boxes.
  struct Box {
    Eigen::Vector2d lo, hi;
    bool occupied;
  };
  std::vector<Box> boxes;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = Eigen::Vector2d::Constant(-1e300);
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const octomap::point3d c = it.getCoordinate();
    const Eigen::Vector3d cm = R * Eigen::Vector3d(c.x(), c.y(), c.z());
    const double half = 0.5 * it.getSize();
    if (cm.z() + half <= g.z_min_m || cm.z() - half >= g.z_max_m) continue;
    Box b{cm.head<2>().array() - half, cm.head<2>().array() + half, tree.isNodeOccupied(*it)};
    lo = lo.cwiseMin(b.lo);
    hi = hi.cwiseMax(b.hi);
    boxes.push_back(b);
  }
  for (const Eigen::Vector3d& p : route_world) {
    const Eigen::Vector2d q = (R * p).head<2>();
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  if (lo.x() > hi.x()) {  // nothing known and no route
    lo = hi = Eigen::Vector2d::Zero();
  }
  const double res = grid.resolution;
  lo.array() -= g.margin_m;
  hi.array() += g.margin_m;
  // Cell boundaries on multiples of the resolution.
  grid.origin = (lo.array() / res).floor() * res;
  grid.width = std::max(1, static_cast<int>(std::ceil((hi.x() - grid.origin.x()) / res - 1e-9)));
  grid.height = std::max(1, static_cast<int>(std::ceil((hi.y() - grid.origin.y()) / res - 1e-9)));
  if (static_cast<int64_t>(grid.width) * grid.height > 400'000'000)
    throw RuntimeError("grid: " + std::to_string(grid.width) + "x" + std::to_string(grid.height) +
                       " cells is too large (raise grid.resolution_m)");

  std::vector<uint8_t> occupied(static_cast<size_t>(grid.width) * grid.height, 0);
  std::vector<uint8_t> free(occupied.size(), 0);
  const double eps = 1e-6;
  for (const Box& b : boxes) {
    const int x0 =
        std::max(0, static_cast<int>(std::floor((b.lo.x() - grid.origin.x()) / res + eps)));
    const int y0 =
        std::max(0, static_cast<int>(std::floor((b.lo.y() - grid.origin.y()) / res + eps)));
    const int x1 =
        std::min(grid.width, static_cast<int>(std::ceil((b.hi.x() - grid.origin.x()) / res - eps)));
    const int y1 = std::min(grid.height,
                            static_cast<int>(std::ceil((b.hi.y() - grid.origin.y()) / res - eps)));
    std::vector<uint8_t>& target = b.occupied ? occupied : free;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) target[static_cast<size_t>(y) * grid.width + x] = 1;
  }
  grid.cells.resize(occupied.size());
  for (size_t i = 0; i < occupied.size(); ++i)
    grid.cells[i] = occupied[i] ? OccupancyGrid::kOccupied
                                : (free[i] ? OccupancyGrid::kFree : OccupancyGrid::kUnknown);
  return grid;
}

namespace {

uint8_t PgmValue(int8_t cell) {
  switch (cell) {
    case OccupancyGrid::kOccupied:
      return 0;
    case OccupancyGrid::kFree:
      return 254;
    default:
      return 205;
  }
}

std::string FormatNumber(double v) {
  std::ostringstream s;
  s.precision(15);
  s << v;
  return s.str();
}

}  // namespace

void WriteGrid(const OccupancyGrid& grid, const std::filesystem::path& pgm_path,
               const std::filesystem::path& yaml_path, const std::filesystem::path& png_path,
               const std::vector<Eigen::Vector3d>& route_world, const ExportOptions& options,
               const std::vector<std::vector<Eigen::Vector3d>>& more_routes) {
  const GridOptions& g = options.grid;
  // Image rows top-down = map y from high to low.
  cv::Mat image(grid.height, grid.width, CV_8UC1);
  for (int y = 0; y < grid.height; ++y) {
    uint8_t* row = image.ptr<uint8_t>(grid.height - 1 - y);
    for (int x = 0; x < grid.width; ++x) row[x] = PgmValue(grid.at(x, y));
  }
  {
    AtomicFileWriter out(pgm_path, /*binary=*/true);
    out.stream() << "P5\n# inspectmap occupancy grid, resolution " << FormatNumber(grid.resolution)
                 << " m/cell\n"
                 << grid.width << " " << grid.height << "\n255\n";
    for (int y = 0; y < grid.height; ++y)
      out.stream().write(reinterpret_cast<const char*>(image.ptr<uint8_t>(y)), grid.width);
    out.Commit();
  }
  {
    std::ostringstream y;
    y << "image: " << pgm_path.filename().string() << "\n"
      << "resolution: " << FormatNumber(grid.resolution) << "\n"
      << "origin: [" << FormatNumber(grid.origin.x()) << ", " << FormatNumber(grid.origin.y())
      << ", 0.0]\n"
      << "negate: 0\n"
      << "occupied_thresh: " << FormatNumber(g.occupied_thresh) << "\n"
      << "free_thresh: " << FormatNumber(g.free_thresh) << "\n"
      << "mode: trinary\n"
      << "# inspectmap: map frame up_axis " << options.up_axis << ", height band ["
      << FormatNumber(g.z_min_m) << ", " << FormatNumber(g.z_max_m) << "] m\n";
    WriteFileAtomic(yaml_path, y.str());
  }
  if (png_path.empty()) return;
  const int s = g.png_scale;
  cv::Mat grey;
  cv::resize(image, grey, cv::Size(grid.width * s, grid.height * s), 0, 0, cv::INTER_NEAREST);
  cv::Mat png;
  cv::cvtColor(grey, png, cv::COLOR_GRAY2BGR);
  const cv::Scalar colours[] = {cv::Scalar(0, 0, 220), cv::Scalar(220, 80, 0), cv::Scalar(200, 0, 200),
                                cv::Scalar(0, 140, 255), cv::Scalar(120, 120, 0)};
  std::vector<const std::vector<Eigen::Vector3d>*> routes = {&route_world};
  for (const auto& r : more_routes) routes.push_back(&r);
  for (size_t k = 0; g.draw_trajectory && k < routes.size(); ++k) {
    if (routes[k]->empty()) continue;
    const Eigen::Matrix3d R = MapFrameFromWorld(options.up_axis);
    std::vector<cv::Point> pts;
    constexpr int kShift = 4;  // sub-pixel drawing
    for (const Eigen::Vector3d& p : *routes[k]) {
      const Eigen::Vector2d q = (R * p).head<2>();
      const double col = (q.x() - grid.origin.x()) / grid.resolution * s;
      const double row = (grid.height - (q.y() - grid.origin.y()) / grid.resolution) * s;
      pts.emplace_back(static_cast<int>(std::lround(col * (1 << kShift))),
                       static_cast<int>(std::lround(row * (1 << kShift))));
    }
    const int thickness = std::max(1, s / 2);
    cv::polylines(png, pts, false, colours[k % 5], thickness, cv::LINE_AA, kShift);
    cv::circle(png, pts.front(), (3 + s) << kShift, cv::Scalar(0, 160, 0), -1, cv::LINE_AA, kShift);
    cv::circle(png, pts.back(), (3 + s) << kShift, cv::Scalar(200, 60, 0), -1, cv::LINE_AA, kShift);
  }
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", png, bytes)) throw RuntimeError("cannot encode " + png_path.string());
  AtomicFileWriter out(png_path, /*binary=*/true);
  out.stream().write(reinterpret_cast<const char*>(bytes.data()),
                     static_cast<std::streamsize>(bytes.size()));
  out.Commit();
}

}  // namespace inspectmap
