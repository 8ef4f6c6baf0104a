# subgoal::figures - figures as functions from data to a Cairo drawing (map heatmaps, learning
# curves, comparison grids), written as PNG, SVG and PDF. Text uses DejaVu Sans (fonts-dejavu-core).
find_package(fmt REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

file(GLOB SUBGOAL_FIGURE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(subgoal_figures STATIC ${SUBGOAL_FIGURE_SOURCES})
add_library(subgoal::figures ALIAS subgoal_figures)
set_target_properties(subgoal_figures PROPERTIES OUTPUT_NAME subgoal_figures EXPORT_NAME figures
                      POSITION_INDEPENDENT_CODE ON)
target_include_directories(subgoal_figures PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(subgoal_figures
  PUBLIC subgoal::core
  PRIVATE fmt::fmt PkgConfig::CAIRO $<BUILD_INTERFACE:subgoal_warnings>)
