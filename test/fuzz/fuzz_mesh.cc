// libFuzzer target: simulator meshes (sim/mesh.h): Wavefront OBJ and PLY (ASCII and
// binary). The first byte picks the format; the rest is the file.
#include "fuzz_support.h"
#include "sim/mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace inspectmap;
  using namespace inspectmap::sim;
  if (size < 1) return 0;
  const bool ply = data[0] & 1;
  const auto path = fuzz::InputFile(ply ? "mesh.ply" : "mesh.obj", data + 1, size - 1);
  fuzz::ExpectCleanParse(ply ? "ply" : "obj", [&] { LoadMesh(path); });
  return 0;
}
