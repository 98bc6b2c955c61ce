inspectmap_module(util
  SOURCES error.cc time.cc text_file.cc atomic_file.cc options.cc log.cc progress.cc sha256.cc binary_io.cc memory.cc run_summary.cc
  PUBLIC_DEPS nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE_DEPS yaml-cpp spdlog::spdlog fmt::fmt)
