// COLMAP sparse model export, text (cameras.txt, images.txt, points3D.txt) and binary
// (cameras.bin, images.bin, points3D.bin) in COLMAP's documented format (COLMAP 3.8,
// doc/format.rst; the binary layout of Reconstruction::Write*Binary).
//
// Mapping (docs/exports.md):
//  - camera i of the map -> CAMERA_ID i + 1; pinhole -> PINHOLE (fx fy cx cy), radtan
//    k1 k2 p1 p2 -> OPENCV, radtan with k3 -> FULL_OPENCV (k4..k6 = 0), equidistant ->
//    OPENCV_FISHEYE. COLMAP puts the centre of the top-left pixel at (0.5, 0.5), ours
//    (OpenCV) at (0, 0): cx, cy and every keypoint are shifted by +0.5 px.
//  - keyframe i -> IMAGE_ID i + 1 with QW QX QY QZ TX TY TZ = T_cam_world
//    (world-to-camera, the inverse of the map's T_world_cam), NAME = the image path
//    (no spaces allowed), POINTS2D = every keypoint (x, y, POINT3D_ID or -1).
//  - exported point j (map order, track length >= min_track_length) -> POINT3D_ID j + 1,
//    ERROR = the map point's error_px, TRACK = (IMAGE_ID, POINT2D_IDX = keypoint index).
// The model folder is written under a temporary name and renamed when complete.
#pragma once

#include <cstdint>
#include <filesystem>

#include "export/export_options.h"
#include "map/map.h"

namespace inspectmap {

// The numbers `colmap model_analyzer` prints for the model.
struct ColmapSummary {
  int64_t cameras = 0;
  int64_t images = 0;  // all registered
  int64_t points = 0;
  int64_t observations = 0;                // sum of track lengths
  double mean_track_length = 0;            // observations / points
  double mean_observations_per_image = 0;  // observations / images
  double mean_reprojection_error = 0;      // mean ERROR of the points [px]
};

// Counts without writing anything.
ColmapSummary SummariseColmapModel(const Map& map, const ColmapOptions& options);

// Writes the model into `dir` (replaced if it exists): text when !binary, else binary.
// Throws InputError for an image name COLMAP cannot store (spaces, newlines).
ColmapSummary WriteColmapModel(const Map& map, const std::filesystem::path& dir, bool binary,
                               const ColmapOptions& options);

}  // namespace inspectmap
