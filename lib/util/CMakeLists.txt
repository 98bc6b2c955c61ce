inspectmap_module(util
  SOURCES error.cc time.cc text_file.cc atomic_file.cc options.cc log.cc progress.cc
  PRIVATE_DEPS yaml-cpp spdlog::spdlog fmt::fmt)
