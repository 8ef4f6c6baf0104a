# subgoal::baselines - the other SubgoalSources (visit frequency, betweenness, cuts, spectral ...).
# Boost.Graph stays inside these .cpp files; Eigen is public (the spectral solvers' header uses
# its matrix types).
find_package(Boost 1.74 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)

file(GLOB SUBGOAL_BASELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(subgoal_baselines STATIC ${SUBGOAL_BASELINE_SOURCES})
add_library(subgoal::baselines ALIAS subgoal_baselines)
set_target_properties(subgoal_baselines PROPERTIES OUTPUT_NAME subgoal_baselines EXPORT_NAME baselines
                      POSITION_INDEPENDENT_CODE ON)
target_include_directories(subgoal_baselines PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(subgoal_baselines
  PUBLIC subgoal::core Eigen3::Eigen
  PRIVATE Boost::headers fmt::fmt $<BUILD_INTERFACE:subgoal_warnings>)
