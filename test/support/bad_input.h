// The check every table-driven bad-input test makes (docs/bad_inputs.md): `run` throws
// an InputError on one line that names `file` and `line` (0: none) as its "FILE:LINE: "
// prefix and says `phrase`; the message is recorded (RecordProperty "error", paths
// relative to `temp_folder`) for scripts/bad_inputs_table.py.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <exception>
#include <filesystem>
#include <string>

#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap::test {

template <typename F>
void ExpectInputError(F&& run, const std::string& file, int64_t line, const std::string& phrase,
                      const std::filesystem::path& temp_folder) {
  try {
    run();
    ADD_FAILURE() << "no InputError: the bad input was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    ::testing::Test::RecordProperty("error", WithoutFolder(what, temp_folder));
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_EQ(e.file(), file) << what;
    EXPECT_EQ(e.line(), line) << what;
    const std::string prefix = file.empty() ? "" : file + (line > 0 ? ":" + std::to_string(line) : "") + ": ";
    EXPECT_EQ(what.rfind(prefix, 0), 0u) << what << "\n does not start with " << prefix;
    EXPECT_NE(what.find(phrase), std::string::npos) << what << "\n lacks: " << phrase;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what();
  }
}

}  // namespace inspectmap::test
