# subgoal_add_library(<name> SOURCES ... [PUBLIC ...] [PRIVATE ...]): the one way a folder declares
# its library: static target subgoal_<name> with the alias and export name subgoal::<name>, the
# folder's include/ as its public include root (installed under include/), position-independent
# code (the Python module links the libraries), C++20, and our warning flags kept private.
function(subgoal_add_library name)
  cmake_parse_arguments(arg "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(subgoal_${name} STATIC ${arg_SOURCES})
  add_library(subgoal::${name} ALIAS subgoal_${name})
  set_target_properties(subgoal_${name} PROPERTIES OUTPUT_NAME subgoal_${name} EXPORT_NAME ${name}
                        POSITION_INDEPENDENT_CODE ON)
  target_include_directories(subgoal_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(subgoal_${name} PUBLIC cxx_std_20)
  target_link_libraries(subgoal_${name} PUBLIC ${arg_PUBLIC} PRIVATE ${arg_PRIVATE} $<BUILD_INTERFACE:subgoal_warnings>)
endfunction()
