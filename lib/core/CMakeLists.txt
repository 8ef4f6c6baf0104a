# subgoal::core - vocabulary types, grid environments, SARSA, the episode loop, the observed
# transition graph, the SubgoalSource interface and registry, the free-energy source, the shared
# post-processing and the detector metrics. It depends on fmt and, inside metrics.cpp, on the
# header-only Boost.Math (the Student-t quantile). Boost is a build-time dependency only (linked
# through BUILD_INTERFACE: nothing of it is compiled into or required from consumers), so a
# consumer that only needs a grid world and a detector finds only fmt.
find_package(fmt REQUIRED)
find_package(Boost 1.74 REQUIRED)

subgoal_add_library(core
  SOURCES src/error.cpp
    src/io.cpp
    src/params.cpp
    src/param_table.cpp
    src/grid_map.cpp
    src/grid_world.cpp
    src/heading_world.cpp
    src/benchmark_rooms.cpp
    src/room_generator.cpp
    src/large_maps.cpp
    src/sarsa.cpp
    src/transition_graph.cpp
    src/state_graph.cpp
    src/postprocess.cpp
    src/metrics.cpp
    src/source.cpp
    src/core_sources.cpp
    src/thompson.cpp
    src/free_energy.cpp
    src/free_energy_fast.cpp
    src/experience.cpp
    src/experiment.cpp
    src/logged_experience.cpp
  PRIVATE fmt::fmt $<BUILD_INTERFACE:Boost::headers>)
