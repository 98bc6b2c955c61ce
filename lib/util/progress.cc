// Progress lines (see progress.h).
#include "util/progress.h"

#include <unistd.h>

#include <cstdio>

namespace inspectmap {

Progress::Progress(std::string label, bool quiet, double period_s)
    : label_(std::move(label)),
      quiet_(quiet),
      tty_(isatty(STDERR_FILENO) != 0),
      period_s_(period_s),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

void Progress::Update(int64_t done, int64_t total) {
  done_ = done;
  total_ = total;
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_print_).count();
  if (since < (tty_ ? 0.2 : period_s_) && done < total) return;
  if (done >= total && !tty_) return;  // Finish() says it
  last_print_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0.0;
  std::fprintf(stderr, "%s%s: %lld/%lld (%.0f%%), %.1f/s, %.0f s elapsed, ETA %.0f s%s", tty_ ? "\r" : "",
               label_.c_str(), static_cast<long long>(done), static_cast<long long>(total),
               total > 0 ? 100.0 * static_cast<double>(done) / static_cast<double>(total) : 100.0,
               rate, elapsed, eta, tty_ ? "   " : "\n");
  std::fflush(stderr);
  printed_ = true;
}

void Progress::Finish() {
  if (quiet_) return;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::fprintf(stderr, "%s%s: %lld done in %.1f s\n", tty_ && printed_ ? "\r" : "", label_.c_str(),
               static_cast<long long>(done_), elapsed);
}

void PhasedProgress::Update(const std::string& phase, int64_t done, int64_t total) {
  if (!current_ || phase != phase_) {
    Finish();
    phase_ = phase;
    current_ = std::make_unique<Progress>(label_ + " " + phase, quiet_);
  }
  current_total_ = total;
  current_->Update(done, total);
}

void PhasedProgress::Finish() {
  if (!current_) return;
  current_->Update(current_total_, current_total_);  // the phase ran to its end
  current_->Finish();
  current_.reset();
}

}  // namespace inspectmap
