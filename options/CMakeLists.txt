# subgoal::options - options from subgoals (initiation sets, policies, terminations), the
# intra-option and SMDP learners, and the options JSON format.
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

file(GLOB SUBGOAL_OPTION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(subgoal_options STATIC ${SUBGOAL_OPTION_SOURCES})
add_library(subgoal::options ALIAS subgoal_options)
set_target_properties(subgoal_options PROPERTIES OUTPUT_NAME subgoal_options EXPORT_NAME options
                      POSITION_INDEPENDENT_CODE ON)
target_include_directories(subgoal_options PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(subgoal_options
  PUBLIC subgoal::core
  PRIVATE fmt::fmt nlohmann_json::nlohmann_json $<BUILD_INTERFACE:subgoal_warnings>)
