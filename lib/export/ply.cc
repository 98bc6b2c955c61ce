#include "export/ply.h"

#include <cmath>
#include <cstring>
#include <sstream>

#include "util/atomic_file.h"

namespace inspectmap {
namespace {

// Appends little-endian bytes of a float / int32 / uint8 (x86 and ARM are little
// endian; the bytes are still assembled explicitly).
void PutF32(std::string& out, float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, 4);
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((bits >> (8 * i)) & 0xFFu));
}
void PutI32(std::string& out, int32_t v) {
  const uint32_t bits = static_cast<uint32_t>(v);
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((bits >> (8 * i)) & 0xFFu));
}

struct Vertex {
  Eigen::Vector3f p;
  std::array<uint8_t, 3> rgb;
};

std::array<uint8_t, 3> Rgb(const std::vector<double>& c) {
  return {static_cast<uint8_t>(std::lround(c[0])), static_cast<uint8_t>(std::lround(c[1])),
          static_cast<uint8_t>(std::lround(c[2]))};
}

}  // namespace

PlyCounts WritePly(const std::filesystem::path& path, const std::vector<ColouredPoint>& points,
                   const std::vector<MapLine>& lines, const std::vector<Eigen::Vector3d>& route,
                   const PlyOptions& options) {
  std::vector<Vertex> vertices;
  std::vector<std::pair<int32_t, int32_t>> edges;
  vertices.reserve(points.size() + 2 * lines.size() + route.size());
  for (const ColouredPoint& p : points) vertices.push_back({p.position.cast<float>(), p.rgb});
  if (options.lines) {
    const auto rgb = Rgb(options.line_rgb);
    for (const MapLine& l : lines) {
      const int32_t i = static_cast<int32_t>(vertices.size());
      vertices.push_back({l.start.cast<float>(), rgb});
      vertices.push_back({l.end.cast<float>(), rgb});
      edges.emplace_back(i, i + 1);
    }
  }
  if (options.trajectory && !route.empty()) {
    const auto rgb = Rgb(options.trajectory_rgb);
    const int32_t first = static_cast<int32_t>(vertices.size());
    for (const Eigen::Vector3d& p : route) vertices.push_back({p.cast<float>(), rgb});
    for (int32_t i = first; i + 1 < static_cast<int32_t>(vertices.size()); ++i)
      edges.emplace_back(i, i + 1);
  }

  std::ostringstream header;
  header << "ply\nformat " << (options.binary ? "binary_little_endian" : "ascii") << " 1.0\n"
         << "comment inspectmap map export: world frame, metres\n"
         << "comment vertices: " << points.size() << " points, "
         << (options.lines ? 2 * lines.size() : 0) << " line endpoints, "
         << (options.trajectory ? route.size() : 0) << " route positions\n"
         << "element vertex " << vertices.size() << "\n"
         << "property float x\nproperty float y\nproperty float z\n"
         << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (!edges.empty())
    header << "element edge " << edges.size() << "\nproperty int vertex1\nproperty int vertex2\n";
  header << "end_header\n";

  AtomicFileWriter out(path, /*binary=*/true);
  out.stream() << header.str();
  std::string body;
  if (options.binary) {
    body.reserve(vertices.size() * 15 + edges.size() * 8);
    for (const Vertex& v : vertices) {
      for (int k = 0; k < 3; ++k) PutF32(body, v.p[k]);
      for (int k = 0; k < 3; ++k) body.push_back(static_cast<char>(v.rgb[k]));
    }
    for (const auto& [a, b] : edges) {
      PutI32(body, a);
      PutI32(body, b);
    }
  } else {
    std::ostringstream s;
    s.precision(9);  // float round trip
    for (const Vertex& v : vertices)
      s << v.p.x() << ' ' << v.p.y() << ' ' << v.p.z() << ' ' << int(v.rgb[0]) << ' '
        << int(v.rgb[1]) << ' ' << int(v.rgb[2]) << '\n';
    for (const auto& [a, b] : edges) s << a << ' ' << b << '\n';
    body = s.str();
  }
  out.stream().write(body.data(), static_cast<std::streamsize>(body.size()));
  out.Commit();
  return {static_cast<int64_t>(vertices.size()), static_cast<int64_t>(edges.size()),
          static_cast<int64_t>(points.size())};
}

}  // namespace inspectmap
