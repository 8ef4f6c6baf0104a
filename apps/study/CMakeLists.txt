# subgoal::study - the study runners: detection sweeps over rooms x slips x runs, the downstream
# options comparison, the continuous-rooms experiment, all on one parallel-runs helper (oneTBB)
# whose results never depend on the thread count.
find_package(TBB REQUIRED)
find_package(fmt REQUIRED)

file(GLOB SUBGOAL_STUDY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
subgoal_add_library(study
  SOURCES ${SUBGOAL_STUDY_SOURCES}
  PUBLIC subgoal::core subgoal::continuous subgoal::options
  PRIVATE TBB::tbb fmt::fmt)
