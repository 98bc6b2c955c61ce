// Peak resident memory of this process (Linux /proc/self/status VmHWM), and a reset of
// that peak (/proc/self/clear_refs "5"), so each pipeline stage run in-process gets its own.
#pragma once

namespace inspectmap {

// Peak resident set size of this process in MiB since start or the last successful
// ResetPeakRss(); from getrusage when /proc is not readable.
double PeakRssMb();

// Resets the peak to the current resident size; false when the kernel does not allow it
// (then PeakRssMb() keeps the whole-process peak).
bool ResetPeakRss();

}  // namespace inspectmap
