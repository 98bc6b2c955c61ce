# Pipeline files, the runner (with a fake command runner: no real subcommands) and the
# run report.
inspectmap_test(pipeline pipeline SOURCES pipeline_test.cc DEPS inspectmap::pipeline)
inspectmap_test(pipeline runner SOURCES runner_test.cc
                DEPS inspectmap::pipeline nlohmann_json::nlohmann_json)
inspectmap_test(pipeline run_report SOURCES run_report_test.cc
                DEPS inspectmap::pipeline inspectmap::eval)
