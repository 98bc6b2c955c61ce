inspectmap_module(eval
  SOURCES eval_options.cc evaluate.cc report.cc compare.cc
  PUBLIC_DEPS inspectmap::io inspectmap::geometry
  PRIVATE_DEPS inspectmap::bag nlohmann_json::nlohmann_json)
# reports/plot_eval.py is run from the source tree unless INSPECTMAP_REPORTS_DIR is set
# at run time.
target_compile_definitions(inspectmap_eval PRIVATE
    INSPECTMAP_REPORTS_DIR="${PROJECT_SOURCE_DIR}/reports")
