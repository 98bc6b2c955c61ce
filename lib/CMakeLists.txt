# Modules in layer order: a module links only modules listed above it.
# See docs/architecture.md.
add_subdirectory(util)
add_subdirectory(geometry)
add_subdirectory(sensors)
add_subdirectory(io)
add_subdirectory(features)
add_subdirectory(sim)
add_subdirectory(inertial)
add_subdirectory(optim)
add_subdirectory(eval)
