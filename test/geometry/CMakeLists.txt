# tests of lib/geometry
