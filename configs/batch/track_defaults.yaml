# `inspectmap track --config` for batch runs that want each system's own defaults
# (pipelines/batch/track_eval.yaml): no section, nothing overridden.
