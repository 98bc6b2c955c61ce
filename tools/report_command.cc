// inspectmap report --run RUN [--out DIR]: one self-contained HTML page (and report.md)
// of a run folder for a person (lib/pipeline/run_report.h); also a pipeline stage.
#include <CLI/CLI.hpp>
#include <iostream>

#include "cli_util.h"
#include "commands.h"
#include "pipeline/run_report.h"

namespace inspectmap::tools {

int RunReport(int argc, char** argv) {
  CLI::App app(
      "Write RUN/report/index.html (self-contained: plots and the grid image embedded) and "
      "report.md: the stages with their times, the tracking summary and lost spans, the "
      "evaluation metrics and plots, the exports with relative links. Missing pieces are "
      "listed as not produced.",
      "inspectmap report");
  std::string run, out;
  app.add_option("--run", run, "run folder (a pipeline run, or a track run)")->required();
  app.add_option("--out", out, "output folder (default RUN/report)");
  if (int code = ParseCli(app, argc, argv); code >= 0) return code;

  const RunReportResult r = WriteRunReport(run, out);
  std::cout << "wrote " << r.html.string() << " and " << r.markdown.filename().string() << " (";
  for (size_t i = 0; i < r.included.size(); ++i) std::cout << (i ? ", " : "") << r.included[i];
  if (r.included.empty()) std::cout << "nothing to report";
  std::cout << ")\n";
  if (!r.not_produced.empty()) {
    std::cout << "not produced:";
    for (const std::string& m : r.not_produced) std::cout << " " << m;
    std::cout << "\n";
  }
  return kExitOk;
}

}  // namespace inspectmap::tools
