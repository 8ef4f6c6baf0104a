# subgoal::core - vocabulary types, grid environments, SARSA, the episode loop, the observed
# transition graph, the SubgoalSource interface and registry, the free-energy source, the shared
# post-processing and the detector metrics. It depends on fmt and, inside metrics.cpp, on the
# header-only Boost.Math (the Student-t quantile). Boost is a build-time dependency only (linked
# through BUILD_INTERFACE: nothing of it is compiled into or required from consumers), so a
# consumer that only needs a grid world and a detector finds only fmt.
find_package(fmt REQUIRED)
find_package(Boost 1.74 REQUIRED)

add_library(subgoal_core STATIC
  src/error.cpp
  src/io.cpp
  src/params.cpp
  src/grid_map.cpp
  src/grid_world.cpp
  src/benchmark_rooms.cpp
  src/room_generator.cpp
  src/sarsa.cpp
  src/transition_graph.cpp
  src/postprocess.cpp
  src/metrics.cpp
  src/source.cpp
  src/thompson.cpp
  src/free_energy.cpp
  src/experiment.cpp
  src/logged_experience.cpp
)
add_library(subgoal::core ALIAS subgoal_core)
set_target_properties(subgoal_core PROPERTIES OUTPUT_NAME subgoal_core EXPORT_NAME core
                      POSITION_INDEPENDENT_CODE ON)
target_include_directories(subgoal_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(subgoal_core PUBLIC cxx_std_20)
target_link_libraries(subgoal_core PRIVATE fmt::fmt $<BUILD_INTERFACE:Boost::headers> $<BUILD_INTERFACE:subgoal_warnings>)
