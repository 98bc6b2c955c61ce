#pragma once
#include "geometry/se3.h"
#include "util/time.h"
