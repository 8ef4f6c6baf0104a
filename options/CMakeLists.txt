# subgoal::options - options from subgoals (initiation sets, policies, terminations), the
# intra-option and SMDP learners, and the options JSON format.
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

file(GLOB SUBGOAL_OPTION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
subgoal_add_library(options
  SOURCES ${SUBGOAL_OPTION_SOURCES}
  PUBLIC subgoal::core
  PRIVATE fmt::fmt nlohmann_json::nlohmann_json)
