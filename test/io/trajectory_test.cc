#include <gtest/gtest.h>
#include "io/trajectory.h"
TEST(Trajectory, Placeholder) {}
