# Everything built on the three modules: the study runners and figures (libraries the CLI, the
# benchmarks and other front ends share), then the subgoal CLI (thin: parse, call the library,
# print) and the benchmark programs.
add_subdirectory(study)
add_subdirectory(figures)
if(NOT SUBGOAL_BUILD_APPS)
  return()
endif()

find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
file(GLOB SUBGOAL_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_library(subgoal_cli STATIC ${SUBGOAL_CLI_SOURCES})
target_include_directories(subgoal_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(subgoal_cli
  PUBLIC subgoal::core subgoal::continuous subgoal::baselines subgoal::options subgoal::study subgoal::figures
  PRIVATE CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json subgoal_warnings)
target_compile_definitions(subgoal_cli PRIVATE SUBGOAL_VERSION="${PROJECT_VERSION}")

# MPI (docs/mpi.md): under `mpirun`, compare, detect and train split their runs across ranks.
# AUTO uses MPI when found (Debian: libopenmpi-dev, openmpi-bin), ON requires it, OFF never.
set(SUBGOAL_WITH_MPI AUTO CACHE STRING "Split compare/detect/train runs across MPI ranks: AUTO, ON or OFF")
set_property(CACHE SUBGOAL_WITH_MPI PROPERTY STRINGS AUTO ON OFF)
set(SUBGOAL_MPI_ENABLED OFF CACHE INTERNAL "Whether the CLI is built with MPI")
set(MPI_CXX_SKIP_MPICXX ON)  # the C API only (the C++ bindings are deprecated)
if(SUBGOAL_WITH_MPI STREQUAL "ON")
  find_package(MPI REQUIRED COMPONENTS CXX)
elseif(SUBGOAL_WITH_MPI STREQUAL "AUTO")
  find_package(MPI COMPONENTS CXX)
elseif(NOT SUBGOAL_WITH_MPI STREQUAL "OFF")
  message(FATAL_ERROR "SUBGOAL_WITH_MPI is '${SUBGOAL_WITH_MPI}' (allowed: AUTO, ON, OFF)")
endif()
if(NOT SUBGOAL_WITH_MPI STREQUAL "OFF" AND MPI_CXX_FOUND)
  target_link_libraries(subgoal_cli PRIVATE MPI::MPI_CXX)
  target_compile_definitions(subgoal_cli PRIVATE SUBGOAL_WITH_MPI)
  set(SUBGOAL_MPI_ENABLED ON CACHE INTERNAL "Whether the CLI is built with MPI")
  message(STATUS "subgoal: MPI sweeps enabled (${MPIEXEC_EXECUTABLE})")
else()
  message(STATUS "subgoal: MPI sweeps disabled (SUBGOAL_WITH_MPI=${SUBGOAL_WITH_MPI}, MPI found: ${MPI_CXX_FOUND})")
endif()

add_executable(subgoal main.cpp)
target_link_libraries(subgoal PRIVATE subgoal_cli subgoal_warnings)
if(SUBGOAL_INSTALL)
  install(TARGETS subgoal RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

if(SUBGOAL_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB SUBGOAL_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  foreach(bench_source ${SUBGOAL_BENCH_SOURCES})
    get_filename_component(bench_name ${bench_source} NAME_WE)
    add_executable(${bench_name} ${bench_source})
    target_link_libraries(${bench_name} PRIVATE subgoal::subgoal benchmark::benchmark subgoal_warnings)
  endforeach()
endif()

# The Python module (on by default when python3-dev, python3-numpy and pybind11-dev are found).
option(SUBGOAL_BUILD_PYTHON "Build the Python module subgoal (apps/python)" ON)
if(SUBGOAL_BUILD_PYTHON)
  add_subdirectory(python)
endif()
