# tests of lib/sensors
