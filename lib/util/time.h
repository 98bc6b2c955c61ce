// Time inside inspectmap is int64_t nanoseconds. Seconds appear only at file
// boundaries; these helpers convert there without losing precision.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace inspectmap {

// Nanoseconds since the data set's epoch (usually Unix time).
using TimeNs = int64_t;

constexpr TimeNs kNsPerSecond = 1'000'000'000;

// Converts seconds (double) to nanoseconds, rounded to the nearest ns.
TimeNs SecondsToNs(double seconds);
// Converts nanoseconds to seconds (double; ~0.2 us resolution at Unix epochs).
double NsToSeconds(TimeNs t_ns);

// Parses a decimal number of seconds such as "1305031102.175304" exactly into
// nanoseconds (digits beyond 9 decimals are rounded). Accepts an optional sign and
// an optional exponent-free fraction. Returns nullopt on anything else.
std::optional<TimeNs> ParseSecondsExact(std::string_view text);
// Parses an integer nanosecond stamp such as "1403715273262142976".
std::optional<TimeNs> ParseNanoseconds(std::string_view text);

// Formats nanoseconds as seconds with 9 decimals, e.g. "1305031102.175304000".
std::string FormatSeconds(TimeNs t_ns, int decimals = 9);

}  // namespace inspectmap
