// The report of a run folder (`inspectmap report --run RUN`, also a pipeline stage):
// one self-contained HTML page for a person, RUN/report/index.html, and report.md with
// the same numbers. It gathers what the run's stages wrote:
// - RUN/manifest.json: the pipeline, versions, seeds and the per-stage table;
// - each track (or baseline) stage's summary.json: frames, tracked/lost, keyframes,
//   map points, ms per frame by stage, and its lost spans; a link to its map.ply;
// - each eval stage's metrics.json (ATE, RPE, alignment, completeness) and its plots
//   (plots/*.png, embedded as base64);
// - each export stage's grid.png (embedded) and relative links to map.ply, map.pcd,
//   the COLMAP folders, octomap.bt/.ot, grid.yaml/.pgm, route.geojson/.kml.
// Without a manifest the stages are found by their files (RUN itself as a track run,
// or folders of RUN holding summary.json, metrics.json, export files). Whatever is
// missing is listed as "not produced"; only an unreadable JSON file is an error.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace inspectmap {

struct RunReportResult {
  std::filesystem::path html;  // OUT/index.html
  std::filesystem::path markdown;  // OUT/report.md
  std::vector<std::string> included;      // sections with content, e.g. "track: track"
  std::vector<std::string> not_produced;  // e.g. "evaluation", "export/octomap.bt"
};

// Writes OUT/index.html and OUT/report.md (each atomically; OUT is created). `out_dir`
// empty = RUN/report. Throws InputError if RUN is not a folder or a JSON file in it
// cannot be parsed.
RunReportResult WriteRunReport(const std::filesystem::path& run_dir,
                               const std::filesystem::path& out_dir = {});

}  // namespace inspectmap
