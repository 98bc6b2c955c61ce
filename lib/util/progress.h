// Progress of a long stage: on a terminal, one self-overwriting line with counts,
// rate and ETA; otherwise (logs, CI) a plain line every `period_s` seconds. Writes to
// stderr so that stdout stays the command's result.
#pragma once

#include <chrono>
#include <cstdint>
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

}  // namespace inspectmap
