#include "util/time.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>

namespace inspectmap {

TimeNs SecondsToNs(double seconds) { return static_cast<TimeNs>(std::llround(seconds * 1e9)); }

double NsToSeconds(TimeNs t_ns) {
  // Split to keep precision for large epochs.
  const TimeNs whole = t_ns / kNsPerSecond;
  const TimeNs frac = t_ns % kNsPerSecond;
  return static_cast<double>(whole) + static_cast<double>(frac) * 1e-9;
}

std::optional<TimeNs> ParseSecondsExact(std::string_view text) {
  if (text.empty()) return std::nullopt;
  bool negative = false;
  size_t i = 0;
  if (text[0] == '-' || text[0] == '+') {
    negative = text[0] == '-';
    i = 1;
  }
  int64_t whole = 0;
  size_t whole_digits = 0;
  for (; i < text.size() && text[i] >= '0' && text[i] <= '9'; ++i, ++whole_digits) {
    if (whole > (INT64_MAX / kNsPerSecond) / 10) return std::nullopt;  // would overflow
    whole = whole * 10 + (text[i] - '0');
  }
  int64_t frac = 0;
  int frac_digits = 0;
  bool round_up = false;
  if (i < text.size() && text[i] == '.') {
    ++i;
    for (; i < text.size() && text[i] >= '0' && text[i] <= '9'; ++i) {
      if (frac_digits < 9) {
        frac = frac * 10 + (text[i] - '0');
        ++frac_digits;
      } else if (frac_digits == 9) {
        round_up = text[i] >= '5';
        ++frac_digits;
      }
    }
  }
  if (i != text.size() || (whole_digits == 0 && frac_digits == 0)) return std::nullopt;
  for (int d = std::min(frac_digits, 9); d < 9; ++d) frac *= 10;
  TimeNs ns = whole * kNsPerSecond + frac + (round_up ? 1 : 0);
  return negative ? -ns : ns;
}

std::optional<TimeNs> ParseNanoseconds(std::string_view text) {
  TimeNs value = 0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

std::string FormatSeconds(TimeNs t_ns, int decimals) {
  const bool negative = t_ns < 0;
  const TimeNs abs_ns = negative ? -t_ns : t_ns;
  TimeNs whole = abs_ns / kNsPerSecond;
  TimeNs frac = abs_ns % kNsPerSecond;
  if (decimals < 9) {
    TimeNs div = 1;
    for (int d = decimals; d < 9; ++d) div *= 10;
    frac = (frac + div / 2) / div;
    TimeNs limit = kNsPerSecond / div;
    if (frac >= limit) {
      frac -= limit;
      ++whole;
    }
  }
  std::string f = std::to_string(frac);
  if (decimals > 0) f.insert(0, static_cast<size_t>(decimals) - f.size(), '0');
  std::string out = (negative ? "-" : "") + std::to_string(whole);
  if (decimals > 0) out += "." + f;
  return out;
}

}  // namespace inspectmap
