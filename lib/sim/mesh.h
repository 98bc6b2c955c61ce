// Triangle meshes for simulated worlds: loaders for Wavefront OBJ and PLY (ASCII,
// binary little and big endian), so a world can hold a CAD export of a building.
//
// Written by us in place of assimp (libassimp-dev is not among the project's
// dependencies): only geometry is read. OBJ: `v x y z [w]` and `f` lines (indices
// `i`, `i/t`, `i//n`, `i/t/n`, negative = relative to the last vertex); polygons are
// fan-triangulated; every other statement (vt, vn, o, g, s, usemtl, mtllib, l, p) is
// ignored. PLY: the `vertex` element's x, y, z properties and the `face` element's
// vertex_indices (or vertex_index) list, polygons fan-triangulated; other elements and
// properties are skipped.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <vector>

namespace inspectmap::sim {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;  // [m] (the file's units)
  std::vector<Eigen::Vector3i> faces;     // 0-based vertex indices
};

// Reads an OBJ file. Throws InputError(file, line, what) for a missing file, a bad
// number, a face with fewer than 3 vertices or an index outside the vertices so far.
TriangleMesh LoadObj(const std::filesystem::path& path);
// Reads a PLY file (ascii, binary_little_endian or binary_big_endian). Throws
// InputError(file, line, what) for a missing file, a bad header (line = header line),
// truncated data, or a face index outside the vertices (line = the face's line in
// ascii files, else 0).
TriangleMesh LoadPly(const std::filesystem::path& path);
// LoadObj or LoadPly by extension (.obj / .ply, any case); else InputError.
TriangleMesh LoadMesh(const std::filesystem::path& path);

}  // namespace inspectmap::sim
