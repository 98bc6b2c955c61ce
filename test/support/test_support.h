// Shared helpers for inspectmap tests: the shared data folder, temporary folders,
// numerical Jacobians.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <string>

namespace inspectmap::test {

// ../shared/data as configured at build time (INSPECTMAP_SHARED_DATA).
std::filesystem::path SharedDataDir();

// True if INSPECTMAP_REQUIRE_SHARED_DATA=1 (set by .ci/run): absent data fails.
bool SharedDataRequired();

// Skips the current test (GTEST_SKIP) when a shared data path is absent, or fails
// it when the environment requires the shared data (CI).
#define IM_REQUIRE_SHARED_DATA(rel_path)                                             \
  do {                                                                               \
    if (!std::filesystem::exists(::inspectmap::test::SharedDataDir() / rel_path)) {  \
      if (::inspectmap::test::SharedDataRequired())                                  \
        FAIL() << "shared data required but not found: " << rel_path;                \
      GTEST_SKIP() << "shared data not found: " << rel_path;                         \
    }                                                                                \
  } while (false)

// A fresh, empty temporary folder removed when the object goes out of scope.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// Writes `content` to `path` (creating parent folders).
void WriteText(const std::filesystem::path& path, const std::string& content);

// Whole file as text ("" if absent).
std::string ReadText(const std::filesystem::path& path);

// `s` with every "FOLDER/" removed: an error message as a catalogue shows it (the
// bad-input tests record it with RecordProperty("error", ...); docs/bad_inputs.md).
inline std::string WithoutFolder(std::string s, const std::filesystem::path& folder) {
  const std::string prefix = folder.string() + "/";
  for (size_t i; (i = s.find(prefix)) != std::string::npos;) s.erase(i, prefix.size());
  return s;
}

// What the exception of type E that f() throws says; "" and a test failure when f
// throws nothing.
template <typename E, typename F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "no exception thrown";
  return "";
}

// Central-difference Jacobian of f: R^N -> R^M at x0.
template <int M, int N>
Eigen::Matrix<double, M, N> NumericalJacobian(
    const std::function<Eigen::Matrix<double, M, 1>(const Eigen::Matrix<double, N, 1>&)>& f,
    const Eigen::Matrix<double, N, 1>& x0, double eps = 1e-6) {
  Eigen::Matrix<double, M, N> J;
  for (int i = 0; i < N; ++i) {
    Eigen::Matrix<double, N, 1> dx = Eigen::Matrix<double, N, 1>::Zero();
    dx[i] = eps;
    J.col(i) = (f(x0 + dx) - f(x0 - dx)) / (2.0 * eps);
  }
  return J;
}

// Asserts two matrices agree within `tol` (max abs difference), printing both.
#define EXPECT_MATRIX_NEAR(a, b, tol)                                              \
  do {                                                                             \
    const auto _a = (a).eval();                                                    \
    const auto _b = (b).eval();                                                    \
    ASSERT_EQ(_a.rows(), _b.rows());                                               \
    ASSERT_EQ(_a.cols(), _b.cols());                                               \
    EXPECT_LE((_a - _b).cwiseAbs().maxCoeff(), (tol)) << "A=\n" << _a << "\nB=\n" << _b; \
  } while (false)

}  // namespace inspectmap::test
