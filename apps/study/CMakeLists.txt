# subgoal::study - the study runners: detection sweeps over rooms x slips x runs, the downstream
# options comparison, the continuous-rooms experiment, all on one parallel-runs helper (oneTBB)
# whose results never depend on the thread count.
find_package(TBB REQUIRED)
find_package(fmt REQUIRED)

file(GLOB SUBGOAL_STUDY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(subgoal_study STATIC ${SUBGOAL_STUDY_SOURCES})
add_library(subgoal::study ALIAS subgoal_study)
set_target_properties(subgoal_study PROPERTIES OUTPUT_NAME subgoal_study EXPORT_NAME study
                      POSITION_INDEPENDENT_CODE ON)
target_include_directories(subgoal_study PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(subgoal_study
  PUBLIC subgoal::core subgoal::continuous subgoal::options
  PRIVATE TBB::tbb fmt::fmt $<BUILD_INTERFACE:subgoal_warnings>)
