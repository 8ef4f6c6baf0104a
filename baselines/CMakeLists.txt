# subgoal::baselines - the other SubgoalSources (visit frequency, betweenness, cuts, spectral ...).
# Boost.Graph stays inside these .cpp files; Eigen is public (the spectral solvers' header uses
# its matrix types).
find_package(Boost 1.74 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)

file(GLOB SUBGOAL_BASELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
subgoal_add_library(baselines
  SOURCES ${SUBGOAL_BASELINE_SOURCES}
  PUBLIC subgoal::core Eigen3::Eigen
  PRIVATE Boost::headers fmt::fmt)
