// Bad input for the simulator's files: OBJ/PLY meshes, scenario YAML and world YAML.
// One named test per case: a valid file has one edit, and the loader must throw an
// InputError whose what() starts with "FILE:LINE: " (or "FILE: ") and says what is
// wrong.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "sim/mesh.h"
#include "sim/simulator.h"
#include "sim/world.h"
#include "support/bad_input.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap::sim {
namespace {

namespace fs = std::filesystem;

// ---- Valid files (line numbers matter: cases edit single lines) -------------

const char* kObj =
    "v 0 0 0\n"   // 1
    "v 1 0 0\n"   // 2
    "v 0 1 0\n"   // 3
    "f 1 2 3\n";  // 4

const char* kPly =
    "ply\n"                                     // 1
    "format ascii 1.0\n"                        // 2
    "element vertex 3\n"                        // 3
    "property float x\n"                        // 4
    "property float y\n"                        // 5
    "property float z\n"                        // 6
    "element face 1\n"                          // 7
    "property list uchar int vertex_indices\n"  // 8
    "end_header\n"                              // 9
    "0 0 0\n"                                   // 10
    "1 0 0\n"                                   // 11
    "0 1 0\n"                                   // 12
    "3 0 1 2\n";                                // 13

const char* kScenario =
    "duration_s: 2\n"    // 1
    "trajectory:\n"      // 2
    "  profile: mav\n";  // 3

const char* kWorld =
    "name: one box\n"                                         // 1
    "ambient: 0.3\n"                                          // 2
    "primitives:\n"                                           // 3
    "  - {type: box, center: [0, 0, 1], size: [1, 1, 1]}\n";  // 4

// The same triangle as binary_little_endian PLY, vertex 1's y = `y1`.
std::string BinaryPly(float y1) {
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  const float v[3][3] = {{0, 0, 0}, {1, y1, 0}, {0, 1, 0}};
  const auto put = [&](const void* p, size_t n) {  // tests run on little-endian hosts
    s.append(static_cast<const char*>(p), n);
  };
  for (const auto& p : v) put(p, sizeof(p));
  s.push_back(3);
  for (int32_t i : {0, 1, 2}) put(&i, 4);
  return s;
}

enum class Kind { kObj, kPly, kScenario, kWorld };

std::string BaseOf(Kind k) {
  switch (k) {
    case Kind::kObj:
      return kObj;
    case Kind::kPly:
      return kPly;
    case Kind::kScenario:
      return kScenario;
    case Kind::kWorld:
      return kWorld;
  }
  return "";
}

fs::path PathOf(const fs::path& dir, Kind k) {
  switch (k) {
    case Kind::kObj:
      return dir / "mesh.obj";
    case Kind::kPly:
      return dir / "mesh.ply";
    case Kind::kScenario:
      return dir / "scenario.yaml";
    case Kind::kWorld:
      return dir / "world.yaml";
  }
  return dir;
}

void Load(Kind k, const fs::path& path) {
  switch (k) {
    case Kind::kObj:
    case Kind::kPly:
      LoadMesh(path);
      break;
    case Kind::kScenario:
      LoadScenario(path);
      break;
    case Kind::kWorld:
      LoadWorld(path);
      break;
  }
}

// The base file of `k` with 1-based line `line` replaced by `text` (nullopt: deleted).
std::string Edit(Kind k, int line, const std::optional<std::string>& text) {
  std::istringstream in(BaseOf(k));
  std::string out, l;
  int n = 0;
  while (std::getline(in, l)) {
    if (++n != line)
      out += l + "\n";
    else if (text)
      out += *text + "\n";
  }
  return out;
}
// The first `lines` lines of the base file of `k`.
std::string Head(Kind k, int lines) {
  std::istringstream in(BaseOf(k));
  std::string out, l;
  for (int n = 0; n < lines && std::getline(in, l); ++n) out += l + "\n";
  return out;
}

struct Case {
  Case(std::string name, Kind kind, std::optional<std::string> content, int64_t line,
       std::string phrase)
      : name(std::move(name)),
        kind(kind),
        content(std::move(content)),
        line(line),
        phrase(std::move(phrase)) {}
  std::string name;
  Kind kind;
  std::optional<std::string> content;  // nullopt: the file is absent
  int64_t line;                        // 1-based line of the error (0 = not line-specific)
  std::string phrase;                  // what the message must say
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

std::vector<Case> Cases() {
  using K = Kind;
  const auto none = std::nullopt;
  std::vector<Case> c;
  // -- OBJ --
  c.emplace_back("ObjWithoutFaces", K::kObj, Head(K::kObj, 3), 3, "OBJ file has no faces");
  c.emplace_back("ObjEmptyFile", K::kObj, "", 0, "OBJ file has no faces");
  c.emplace_back("ObjNanVertex", K::kObj, Edit(K::kObj, 2, "v 1 nan 0"), 2,
                 "vertex needs 3 numbers: 'v 1 nan 0'");
  c.emplace_back("ObjInfVertex", K::kObj, Edit(K::kObj, 3, "v 0 1 -inf"), 3,
                 "vertex needs 3 numbers: 'v 0 1 -inf'");
  c.emplace_back("ObjNanVertexWeight", K::kObj, Edit(K::kObj, 2, "v 1 0 0 nan"), 2,
                 "bad vertex weight: 'v 1 0 0 nan'");

  // -- PLY --
  c.emplace_back("PlyWithoutFaces", K::kPly,
                 Edit(K::kPly, 13, none).replace(BaseOf(K::kPly).find("face 1"), 6, "face 0"), 0,
                 "PLY file has no faces");
  c.emplace_back(
      "PlyWithoutFaceElement", K::kPly,
      Edit(K::kPly, 13, none)
          .replace(BaseOf(K::kPly).find("element face 1\nproperty list uchar int vertex_indices\n"),
                   std::strlen("element face 1\nproperty list uchar int vertex_indices\n"), ""),
      0, "PLY file has no faces");
  c.emplace_back("PlyWrongMagic", K::kPly, Edit(K::kPly, 1, "plyx"), 1,
                 "not a PLY file (no 'ply' magic)");
  c.emplace_back("PlyMagicLineMissing", K::kPly, Edit(K::kPly, 1, none), 1,
                 "not a PLY file (no 'ply' magic)");
  c.emplace_back("PlyFormatLineMissing", K::kPly, Edit(K::kPly, 2, none), 8,
                 "PLY header has no format line");
  c.emplace_back("PlyUnknownFormat", K::kPly, Edit(K::kPly, 2, "format binary_middle_endian 1.0"),
                 2, "unknown PLY format 'binary_middle_endian'");
  c.emplace_back("PlyHeaderEndsWithoutEndHeader", K::kPly, Head(K::kPly, 8), 8,
                 "PLY header has no end_header");
  c.emplace_back("PlyEndHeaderLineMissing", K::kPly, Edit(K::kPly, 9, none), 9,
                 "unknown PLY header line: '0 0 0'");
  c.emplace_back("PlyPropertyBeforeElement", K::kPly, Edit(K::kPly, 3, none), 3,
                 "property before any element");
  c.emplace_back("PlyVertexWithoutZ", K::kPly, Edit(K::kPly, 6, "property float w"), 0,
                 "PLY vertex element lacks x, y or z");
  // Truncated ascii data: the line is the last one the file has.
  c.emplace_back("PlyAsciiTruncatedInFaces", K::kPly, Head(K::kPly, 12), 12,
                 "PLY data is truncated (element face)");
  c.emplace_back("PlyAsciiTruncatedInVertices", K::kPly, Head(K::kPly, 11), 11,
                 "PLY data is truncated (element vertex)");
  c.emplace_back("PlyAsciiShortVertexRow", K::kPly, Edit(K::kPly, 12, "0 1"), 12,
                 "bad or missing number in element vertex");
  c.emplace_back("PlyAsciiNanVertex", K::kPly, Edit(K::kPly, 11, "nan 0 0"), 11,
                 "bad or missing number in element vertex");
  c.emplace_back("PlyAsciiInfVertex", K::kPly, Edit(K::kPly, 10, "0 inf 0"), 10,
                 "bad or missing number in element vertex");
  c.emplace_back("PlyBadListLength", K::kPly, Edit(K::kPly, 13, "-1 0 1 2"), 13, "bad list length");
  c.emplace_back("PlyFaceWithTwoVertices", K::kPly, Edit(K::kPly, 13, "2 0 1"), 13,
                 "a face needs at least 3 vertices");
  c.emplace_back("PlyBinaryNanVertex", K::kPly, BinaryPly(std::numeric_limits<float>::quiet_NaN()),
                 0, "not finite");

  // -- scenario YAML --
  c.emplace_back("ScenarioFileMissing", K::kScenario, none, 0, "file does not exist");
  c.emplace_back("ScenarioInvalidYamlSyntax", K::kScenario,
                 Edit(K::kScenario, 3, "  profile: [mav"), 4, "invalid YAML");
  c.emplace_back("ScenarioNanNumber", K::kScenario, Edit(K::kScenario, 1, "duration_s: .nan"), 1,
                 "option 'duration_s' must be finite");
  c.emplace_back("ScenarioNanWaypoint", K::kScenario,
                 std::string(kScenario) + "  waypoints: [0, 0, 1, 0,  1, .nan, 1, 0]\n", 4,
                 "option 'trajectory.waypoints' holds a non-finite number");

  // -- world YAML --
  c.emplace_back("WorldFileMissing", K::kWorld, none, 0, "world file does not exist");
  c.emplace_back("WorldInvalidYamlSyntax", K::kWorld,
                 Edit(K::kWorld, 4, "  - {type: box, center: [0, 0, 1], size: [1, 1, 1]"), 5,
                 "invalid YAML");
  c.emplace_back("WorldTabIndentation", K::kWorld, Edit(K::kWorld, 2, "\tambient: 0.3"), 2,
                 "invalid YAML");
  c.emplace_back("WorldNanCentre", K::kWorld,
                 Edit(K::kWorld, 4, "  - {type: box, center: [0, .nan, 1], size: [1, 1, 1]}"), 4,
                 "key 'center' must be finite");
  c.emplace_back("WorldInfAmbient", K::kWorld, Edit(K::kWorld, 2, "ambient: .inf"), 2,
                 "key 'ambient' must be finite");
  c.emplace_back("WorldWithoutPrimitives", K::kWorld, Head(K::kWorld, 2), 1,
                 "a world needs a non-empty list 'primitives'");
  return c;
}

class SimFileBadInput : public ::testing::TestWithParam<Case> {};

TEST_P(SimFileBadInput, ThrowsInputErrorNamingFileLineAndProblem) {
  const Case& c = GetParam();
  inspectmap::test::TempDir dir;
  const fs::path path = PathOf(dir.path(), c.kind);
  // The unedited file loads: the error below comes from the one edit.
  inspectmap::test::WriteText(path, BaseOf(c.kind));
  ASSERT_NO_THROW(Load(c.kind, path));
  if (c.content)
    inspectmap::test::WriteText(path, *c.content);
  else
    fs::remove(path);
  test::ExpectInputError([&] { Load(c.kind, path); }, path.string(), c.line, c.phrase, dir.path());
}

INSTANTIATE_TEST_SUITE_P(SimFiles, SimFileBadInput, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return info.param.name;
                         });

// The binary PLY writer above is right: with a finite y it loads the triangle.
TEST(SimFileHelpers, BinaryPlyHelperIsValid) {
  inspectmap::test::TempDir dir;
  inspectmap::test::WriteText(dir / "t.ply", BinaryPly(0.0f));
  const TriangleMesh mesh = LoadMesh(dir / "t.ply");
  ASSERT_EQ(mesh.vertices.size(), 3u);
  EXPECT_EQ(mesh.faces.size(), 1u);
  EXPECT_EQ(mesh.vertices[1].x(), 1.0);
}

}  // namespace
}  // namespace inspectmap::sim
