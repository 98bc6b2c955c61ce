# tests of lib/geometry
foreach(name so3 se3 sim3 interpolation align triangulation)
  inspectmap_test(geometry ${name} SOURCES ${name}_test.cc DEPS inspectmap::geometry)
endforeach()
