#include "sim/mesh.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include "util/error.h"

namespace inspectmap::sim {
namespace {

void RequireFile(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path.string(), 0, "mesh file does not exist");
}

bool ParseDouble(const std::string& s, double* v) {
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, *v);
  return r.ec == std::errc() && r.ptr == end && std::isfinite(*v);
}

bool ParseLong(const std::string& s, long* v) {
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, *v);
  return r.ec == std::errc() && r.ptr == end;
}

// Fan triangulation of one polygon (indices already checked).
void AddPolygon(const std::vector<int>& poly, TriangleMesh* mesh) {
  for (size_t i = 1; i + 1 < poly.size(); ++i)
    mesh->faces.emplace_back(poly[0], poly[i], poly[i + 1]);
}

// ---- PLY ----

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

bool PlyTypeFromString(const std::string& s, PlyType* t) {
  static const std::pair<const char*, PlyType> kNames[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},    {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16},  {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},    {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const auto& [name, type] : kNames)
    if (s == name) {
      *t = type;
      return true;
    }
  return false;
}

int PlySize(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 1;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;
};

struct PlyElement {
  std::string name;
  long count = 0;
  std::vector<PlyProperty> properties;
};

// Reads binary values of a PLY body.
class PlyBinaryReader {
 public:
  PlyBinaryReader(const std::string& data, size_t pos, bool big_endian, std::string file)
      : data_(data), pos_(pos), big_(big_endian), file_(std::move(file)) {}
  double Read(PlyType t) {
    const int n = PlySize(t);
    if (pos_ + n > data_.size()) throw InputError(file_, 0, "PLY data is truncated");
    unsigned char b[8];
    std::memcpy(b, data_.data() + pos_, n);
    pos_ += n;
    if (big_ != (std::endian::native == std::endian::big)) std::reverse(b, b + n);
    switch (t) {
      case PlyType::kInt8:
        return static_cast<int8_t>(b[0]);
      case PlyType::kUint8:
        return b[0];
      case PlyType::kInt16: {
        int16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      case PlyType::kUint16: {
        uint16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      case PlyType::kInt32: {
        int32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case PlyType::kUint32: {
        uint32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case PlyType::kFloat32: {
        float v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case PlyType::kFloat64: {
        double v;
        std::memcpy(&v, b, 8);
        return v;
      }
    }
    return 0;
  }

 private:
  const std::string& data_;
  size_t pos_;
  bool big_;
  std::string file_;
};

}  // namespace

TriangleMesh LoadObj(const std::filesystem::path& path) {
  RequireFile(path);
  const std::string file = path.string();
  std::ifstream in(path);
  TriangleMesh mesh;
  std::string line;
  int line_no = 0;
  std::vector<int> poly;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ss(line);
    std::string key;
    if (!(ss >> key) || key[0] == '#') continue;
    if (key == "v") {
      Eigen::Vector3d p;
      std::string tok;
      for (int i = 0; i < 3; ++i)
        if (!(ss >> tok) || !ParseDouble(tok, &p[i]))
          throw InputError(file, line_no, "vertex needs 3 numbers: '" + line + "'");
      double w = 1;
      if (ss >> tok) {
        if (!ParseDouble(tok, &w) || w == 0)
          throw InputError(file, line_no, "bad vertex weight: '" + line + "'");
      }
      mesh.vertices.push_back(p / w);
    } else if (key == "f") {
      poly.clear();
      std::string tok;
      const long nv = static_cast<long>(mesh.vertices.size());
      while (ss >> tok) {
        long i = 0;
        if (!ParseLong(tok.substr(0, tok.find('/')), &i))
          throw InputError(file, line_no, "bad face index '" + tok + "'");
        const long index = i > 0 ? i - 1 : nv + i;  // negative: relative to the last vertex
        if (i == 0 || index < 0 || index >= nv)
          throw InputError(file, line_no,
                           "face index " + std::to_string(i) + " outside the " +
                               std::to_string(nv) + " vertices so far");
        poly.push_back(static_cast<int>(index));
      }
      if (poly.size() < 3) throw InputError(file, line_no, "a face needs at least 3 vertices");
      AddPolygon(poly, &mesh);
    }
    // vt, vn, o, g, s, usemtl, mtllib, l, p, ...: not geometry we render.
  }
  if (mesh.faces.empty()) throw InputError(file, line_no, "OBJ file has no faces");
  return mesh;
}

TriangleMesh LoadPly(const std::filesystem::path& path) {
  RequireFile(path);
  const std::string file = path.string();
  std::ifstream in(path, std::ios::binary);
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Header.
  size_t pos = 0;
  int line_no = 0;
  std::string format;
  std::vector<PlyElement> elements;
  bool ended = false;
  while (pos < data.size()) {
    const size_t eol = data.find('\n', pos);
    if (eol == std::string::npos) break;
    std::string line = data.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (line_no == 1) {
      if (key != "ply") throw InputError(file, 1, "not a PLY file (no 'ply' magic)");
      continue;
    }
    if (key == "format") {
      ss >> format;
      if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian")
        throw InputError(file, line_no, "unknown PLY format '" + format + "'");
    } else if (key == "element") {
      PlyElement e;
      std::string count;
      if (!(ss >> e.name >> count) || !ParseLong(count, &e.count) || e.count < 0)
        throw InputError(file, line_no, "bad element line: '" + line + "'");
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) throw InputError(file, line_no, "property before any element");
      PlyProperty p;
      std::string type;
      ss >> type;
      if (type == "list") {
        std::string ct, it;
        ss >> ct >> it;
        p.is_list = true;
        if (!PlyTypeFromString(ct, &p.count_type) || !PlyTypeFromString(it, &p.type))
          throw InputError(file, line_no, "bad list property: '" + line + "'");
      } else if (!PlyTypeFromString(type, &p.type)) {
        throw InputError(file, line_no, "unknown property type '" + type + "'");
      }
      ss >> p.name;
      elements.back().properties.push_back(p);
    } else if (key == "end_header") {
      ended = true;
      break;
    } else if (key != "comment" && key != "obj_info" && !key.empty()) {
      throw InputError(file, line_no, "unknown PLY header line: '" + line + "'");
    }
  }
  if (!ended) throw InputError(file, line_no, "PLY header has no end_header");
  if (format.empty()) throw InputError(file, line_no, "PLY header has no format line");

  TriangleMesh mesh;
  const bool ascii = format == "ascii";
  PlyBinaryReader bin(data, pos, format == "binary_big_endian", file);
  // ASCII body: one element instance per line.
  std::istringstream body(ascii ? data.substr(pos) : std::string());
  int body_line = line_no;
  std::vector<int> poly;
  for (const PlyElement& e : elements) {
    int xi = -1, yi = -1, zi = -1, list = -1;
    for (size_t k = 0; k < e.properties.size(); ++k) {
      const std::string& n = e.properties[k].name;
      if (n == "x") xi = static_cast<int>(k);
      if (n == "y") yi = static_cast<int>(k);
      if (n == "z") zi = static_cast<int>(k);
      if (e.properties[k].is_list && (n == "vertex_indices" || n == "vertex_index"))
        list = static_cast<int>(k);
    }
    if (e.name == "vertex" && (xi < 0 || yi < 0 || zi < 0))
      throw InputError(file, 0, "PLY vertex element lacks x, y or z");
    for (long r = 0; r < e.count; ++r) {
      std::istringstream row;
      if (ascii) {
        std::string line;
        if (!std::getline(body, line))
          throw InputError(file, body_line, "PLY data is truncated (element " + e.name + ")");
        ++body_line;
        row.str(line);
      }
      const auto value = [&](PlyType t) -> double {
        if (!ascii) {
          const double v = bin.Read(t);
          if (!std::isfinite(v)) throw InputError(file, 0, "element " + e.name + ": value is not finite");
          return v;
        }
        std::string tok;
        double v = 0;
        if (!(row >> tok) || !ParseDouble(tok, &v))
          throw InputError(file, body_line, "bad or missing number in element " + e.name);
        return v;
      };
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      poly.clear();
      for (size_t k = 0; k < e.properties.size(); ++k) {
        const PlyProperty& prop = e.properties[k];
        if (prop.is_list) {
          const double n = value(prop.count_type);
          if (n < 0 || n > 1e6) throw InputError(file, ascii ? body_line : 0, "bad list length");
          for (int i = 0; i < static_cast<int>(n); ++i) {
            const double v = value(prop.type);
            if (static_cast<int>(k) != list) continue;
            // A vertex index: a whole number an int holds (fuzz finding: 1e14 was cast).
            if (!(v >= 0 && v < 2147483647.0 && v == std::floor(v)))
              throw InputError(file, ascii ? body_line : 0, "bad vertex index in element " + e.name);
            poly.push_back(static_cast<int>(v));
          }
        } else {
          const double v = value(prop.type);
          if (static_cast<int>(k) == xi) p.x() = v;
          if (static_cast<int>(k) == yi) p.y() = v;
          if (static_cast<int>(k) == zi) p.z() = v;
        }
      }
      if (e.name == "vertex") {
        mesh.vertices.push_back(p);
      } else if (e.name == "face" && list >= 0) {
        if (poly.size() < 3)
          throw InputError(file, ascii ? body_line : 0, "a face needs at least 3 vertices");
        for (int i : poly)
          if (i < 0 || i >= static_cast<int>(mesh.vertices.size()))
            throw InputError(file, ascii ? body_line : 0,
                             "face index " + std::to_string(i) + " outside the " +
                                 std::to_string(mesh.vertices.size()) + " vertices");
        AddPolygon(poly, &mesh);
      }
    }
  }
  if (mesh.faces.empty()) throw InputError(file, 0, "PLY file has no faces");
  return mesh;
}

TriangleMesh LoadMesh(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".obj") return LoadObj(path);
  if (ext == ".ply") return LoadPly(path);
  throw InputError(path.string(), 0, "unknown mesh format '" + ext + "' (.obj or .ply)");
}

}  // namespace inspectmap::sim
