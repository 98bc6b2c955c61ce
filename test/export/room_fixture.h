// A gtest fixture holding one rendered room map (room_map.h) for every test of a suite:
// the room is rendered once in SetUpTestSuite and removed with its folder at the end.
#pragma once

#include <gtest/gtest.h>

#include "room_map.h"
#include "support/test_support.h"

namespace inspectmap::test {

class RoomMapTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    spec_ = new RoomSpec;
    map_ = new Map(MakeRoomMap(dir_->path() / "room", *spec_));
  }
  static void TearDownTestSuite() {
    delete map_;
    delete spec_;
    delete dir_;
    map_ = nullptr;
    spec_ = nullptr;
    dir_ = nullptr;
  }
  static inline TempDir* dir_ = nullptr;
  static inline RoomSpec* spec_ = nullptr;
  static inline Map* map_ = nullptr;
};

}  // namespace inspectmap::test
