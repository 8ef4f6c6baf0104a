# subgoal::figures - figures as functions from data to a Cairo drawing (map heatmaps, learning
# curves, comparison grids), written as PNG, SVG and PDF. Text uses DejaVu Sans (fonts-dejavu-core).
find_package(fmt REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

file(GLOB SUBGOAL_FIGURE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
subgoal_add_library(figures
  SOURCES ${SUBGOAL_FIGURE_SOURCES}
  PUBLIC subgoal::core
  PRIVATE fmt::fmt PkgConfig::CAIRO)
