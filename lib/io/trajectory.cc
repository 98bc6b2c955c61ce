#include "io/trajectory.h"
