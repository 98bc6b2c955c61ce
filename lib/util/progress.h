// Progress of a long stage: on a terminal, one self-overwriting line with counts,
// rate, elapsed time and ETA; otherwise (logs, CI) a plain line every `period_s`
// seconds. Writes to stderr so that stdout stays the command's result.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace inspectmap {

class Progress {
 public:
  // quiet: print nothing. period_s: seconds between plain lines when not a terminal.
  explicit Progress(std::string label, bool quiet = false, double period_s = 10.0);
  void Update(int64_t done, int64_t total);
  // Ends the line (terminal) and prints the total time.
  void Finish();

 private:
  std::string label_;
  bool quiet_, tty_;
  double period_s_;
  std::chrono::steady_clock::time_point start_, last_print_;
  int64_t done_ = 0, total_ = 0;
  bool printed_ = false;
};

// How library loops report progress: `done` of `total` items.
using ProgressFn = std::function<void(int64_t done, int64_t total)>;
// The same for work in named phases (refine: "vocabulary", "loops", "bundle adjustment").
using PhaseProgressFn = std::function<void(const std::string& phase, int64_t done, int64_t total)>;

// One Progress line per phase, "<label> <phase>: ...": a new phase ends the previous
// line. Pass Fn() to a library call; Finish() ends the last phase.
class PhasedProgress {
 public:
  explicit PhasedProgress(std::string label, bool quiet = false) : label_(std::move(label)), quiet_(quiet) {}
  PhaseProgressFn Fn() {
    return [this](const std::string& phase, int64_t done, int64_t total) { Update(phase, done, total); };
  }
  void Update(const std::string& phase, int64_t done, int64_t total);
  void Finish();

 private:
  std::string label_, phase_;
  bool quiet_;
  int64_t current_total_ = 0;
  std::unique_ptr<Progress> current_;
};

}  // namespace inspectmap
