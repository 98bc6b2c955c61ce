#include "geometry/se3.h"
