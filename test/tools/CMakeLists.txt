# End-to-end tests of the inspectmap binary: exit codes, one-line errors, summaries.
inspectmap_test(tools cli SOURCES cli_test.cc DEPS inspectmap::util)
target_compile_definitions(test_tools_cli PRIVATE INSPECTMAP_BINARY="$<TARGET_FILE:inspectmap>")
add_dependencies(test_tools_cli inspectmap)
# inspectmap eval / compare end to end: exit codes, outputs, the shared baselines.
inspectmap_test(tools eval_cli SOURCES eval_cli_test.cc DEPS inspectmap::util)
target_compile_definitions(test_tools_eval_cli PRIVATE INSPECTMAP_BINARY="$<TARGET_FILE:inspectmap>")
add_dependencies(test_tools_eval_cli inspectmap)
target_compile_definitions(test_tools_cli PRIVATE INSPECTMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# inspectmap features bench end to end on the shared Oxford boat set.
inspectmap_test(tools features_cli SOURCES features_cli_test.cc DEPS inspectmap::util)
target_compile_definitions(test_tools_features_cli PRIVATE INSPECTMAP_BINARY="$<TARGET_FILE:inspectmap>")
add_dependencies(test_tools_features_cli inspectmap)
# inspectmap export end to end on a simulated room's run folder.
inspectmap_test(tools export_cli SOURCES export_cli_test.cc
                DEPS inspectmap::map inspectmap::io inspectmap_test_room)
target_compile_definitions(test_tools_export_cli PRIVATE INSPECTMAP_BINARY="$<TARGET_FILE:inspectmap>")
add_dependencies(test_tools_export_cli inspectmap)
# inspectmap track end to end on the TUM fr1/xyz slice (issue 6).
inspectmap_test(tools track_cli SOURCES track_cli_test.cc DEPS inspectmap::util)
target_compile_definitions(test_tools_track_cli PRIVATE INSPECTMAP_BINARY="$<TARGET_FILE:inspectmap>"
                           INSPECTMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_tools_track_cli inspectmap)
# inspectmap run / report end to end: a tiny simulate + eval + report pipeline.
inspectmap_test(tools run_cli SOURCES run_cli_test.cc DEPS inspectmap::util)
target_compile_definitions(test_tools_run_cli PRIVATE INSPECTMAP_BINARY="$<TARGET_FILE:inspectmap>"
                           INSPECTMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_tools_run_cli inspectmap)
# Reliability end to end (issue 22): byte-identical reruns (1 and 2 threads), SIGKILL and resume.
inspectmap_test(tools reliability SOURCES reliability_test.cc DEPS inspectmap::util)
target_compile_definitions(test_tools_reliability PRIVATE INSPECTMAP_BINARY="$<TARGET_FILE:inspectmap>"
                           INSPECTMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_tools_reliability inspectmap)
inspectmap_test_timeout(tools/reliability 900)
# Garbled JSON inputs end to end: report --run (summary/timing/metrics/manifest.json) and
# eval --alignment-from metrics.json: exit code 2, one line naming the file.
inspectmap_test(tools report_bad_input SOURCES report_bad_input_test.cc DEPS inspectmap::util)
target_compile_definitions(test_tools_report_bad_input PRIVATE INSPECTMAP_BINARY="$<TARGET_FILE:inspectmap>")
add_dependencies(test_tools_report_bad_input inspectmap)
# inspectmap batch end to end on Snakemake (the small batch, a failing row, bad files).
inspectmap_test(tools batch_cli SOURCES batch_cli_test.cc DEPS inspectmap::util)
target_compile_definitions(test_tools_batch_cli PRIVATE INSPECTMAP_BINARY="$<TARGET_FILE:inspectmap>"
                           INSPECTMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_tools_batch_cli inspectmap)
# The same batch through a real single-node Slurm (scripts/slurm_local.sh); label heavy.
add_test(NAME tools/batch_slurm
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/batch_slurm_test.sh $<TARGET_FILE:inspectmap> ${PROJECT_SOURCE_DIR})
set_tests_properties(tools/batch_slurm PROPERTIES LABELS "heavy;slurm" TIMEOUT 600
                     ENVIRONMENT "INSPECTMAP_SHARED_DATA=${INSPECTMAP_SHARED_DATA}")
# Bags on the command line: info, eval between bag topics, import (and cut short).
inspectmap_test(tools bag_cli SOURCES bag_cli_test.cc DEPS inspectmap::util)
target_compile_definitions(test_tools_bag_cli PRIVATE INSPECTMAP_BINARY="$<TARGET_FILE:inspectmap>")
add_dependencies(test_tools_bag_cli inspectmap)
