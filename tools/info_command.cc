#include "commands.h"

namespace inspectmap::tools {
int RunInfo(int, char**) { return kExitOk; }
}  // namespace inspectmap::tools
