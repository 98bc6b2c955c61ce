# The single `inspectmap` binary: thin subcommands that parse, validate, call the
# library and map errors to exit codes (0 ok, 1 failure while running, 2 bad input).
add_executable(inspectmap main.cc cli_util.cc info_command.cc eval_command.cc
               compare_command.cc simulate_command.cc features_command.cc)
target_link_libraries(inspectmap PRIVATE inspectmap::io inspectmap::bag inspectmap::eval inspectmap::sim inspectmap::features
                      CLI11::CLI11 TBB::tbb opencv_core)
target_compile_options(inspectmap PRIVATE -Wall -Wextra)
# `inspectmap import`: bags into run folders (lib/bag).
target_sources(inspectmap PRIVATE import_command.cc)
# `inspectmap baseline`: peer systems (docs/baselines.md).
target_sources(inspectmap PRIVATE baseline_command.cc)
target_link_libraries(inspectmap PRIVATE inspectmap::baselines)
# `inspectmap track`: the RGB-D system (lib/rgbd).
target_sources(inspectmap PRIVATE track_command.cc)
target_link_libraries(inspectmap PRIVATE inspectmap::slam inspectmap::estimator)
# `inspectmap export`: map exports (lib/export, docs/exports.md).
target_sources(inspectmap PRIVATE export_command.cc)
target_link_libraries(inspectmap PRIVATE inspectmap::export)
# `inspectmap run` (pipelines) and `inspectmap report` (lib/pipeline, docs/pipelines.md).
target_sources(inspectmap PRIVATE run_command.cc report_command.cc batch_command.cc)
target_link_libraries(inspectmap PRIVATE inspectmap::pipeline)
target_compile_definitions(inspectmap PRIVATE INSPECTMAP_VERSION="${PROJECT_VERSION}")
# `inspectmap refine` (loop closure + global BA) and `inspectmap vocab` (lib/loop, lib/place,
# docs/loop.md).
target_sources(inspectmap PRIVATE refine_command.cc merge_command.cc)
target_link_libraries(inspectmap PRIVATE inspectmap::loop inspectmap::place nlohmann_json::nlohmann_json fmt::fmt)
# `inspectmap localise`: a new run localised in a saved map (lib/localise, docs/localise.md).
target_sources(inspectmap PRIVATE localise_command.cc)
target_link_libraries(inspectmap PRIVATE inspectmap::localise)
