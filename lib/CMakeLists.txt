# subgoal::core - vocabulary types, environments, SARSA, the episode loop, the SubgoalSource
# interface and registry, the free-energy source, shared post-processing, metrics and plotting.
add_library(subgoal_core STATIC
  src/error.cpp
  src/io.cpp
  src/params.cpp
  src/grid_map.cpp
  src/grid_world.cpp
  src/benchmark_rooms.cpp
  src/sarsa.cpp
  src/postprocess.cpp
  src/metrics.cpp
  src/source.cpp
  src/thompson.cpp
  src/free_energy.cpp
  src/experiment.cpp
  src/sweep.cpp
  src/plot.cpp
  src/logged_experience.cpp
)
# The continuous-rooms part (issue: continuous rooms) lists its own files here.
include(${CMAKE_CURRENT_SOURCE_DIR}/continuous.cmake OPTIONAL)

add_library(subgoal::core ALIAS subgoal_core)
set_target_properties(subgoal_core PROPERTIES OUTPUT_NAME subgoal_core EXPORT_NAME core
                      POSITION_INDEPENDENT_CODE ON)
target_include_directories(subgoal_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(subgoal_core PUBLIC cxx_std_20)
target_link_libraries(subgoal_core
  PUBLIC Eigen3::Eigen
  PRIVATE fmt::fmt TBB::tbb PkgConfig::STB $<BUILD_INTERFACE:subgoal_warnings>)
