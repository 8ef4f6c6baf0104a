# The library's own layers: the core (no heavy dependency) and the continuous rooms (Eigen).
add_subdirectory(core)
add_subdirectory(continuous)
