# Tutorial programs: each docs/examples/NAME.cpp is built, run by CTest, and its standard output
# compared with NAME.expected, so the docs cannot drift from the code.
file(GLOB SUBGOAL_EXAMPLES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(example_source ${SUBGOAL_EXAMPLES})
  get_filename_component(example ${example_source} NAME_WE)
  add_executable(example_${example} ${example_source})
  target_link_libraries(example_${example} PRIVATE subgoal::subgoal subgoal_warnings)
  add_test(NAME docs.${example}
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:example_${example}>
                   -DEXPECTED=${CMAKE_CURRENT_SOURCE_DIR}/${example}.expected
                   -DWORKDIR=${CMAKE_CURRENT_BINARY_DIR}/${example}.work
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_example.cmake)
  set_tests_properties(docs.${example} PROPERTIES LABELS docs TIMEOUT 300)
endforeach()
