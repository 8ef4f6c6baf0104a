cmake_minimum_required(VERSION 3.24)
project(subgoal VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Subgoal (bottleneck) discovery and options for hierarchical RL")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SUBGOAL_BUILD_TESTS "Build the doctest suite" ${PROJECT_IS_TOP_LEVEL})
option(SUBGOAL_BUILD_APPS "Build the subgoal CLI and benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(SUBGOAL_BUILD_DOCS "Build and run the tutorial examples" ${PROJECT_IS_TOP_LEVEL})
option(SUBGOAL_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(SUBGOAL_WERROR "Treat warnings as errors" OFF)
option(SUBGOAL_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(SUBGOAL_INSTALL "Generate the install target" ${PROJECT_IS_TOP_LEVEL})

include(GNUInstallDirs)
include(cmake/warnings.cmake)

# Each folder is one layer and finds its own third-party packages; dependencies point one way:
#   apps/ (study, figures, CLI, benchmarks) -> options/, baselines/ -> lib/ (core, continuous)
add_subdirectory(lib)
add_subdirectory(baselines)
add_subdirectory(options)
add_subdirectory(apps)

# The umbrella target: every library of the project.
add_library(subgoal_all INTERFACE)
set_target_properties(subgoal_all PROPERTIES EXPORT_NAME subgoal)
target_link_libraries(subgoal_all INTERFACE subgoal::core subgoal::continuous subgoal::baselines subgoal::options
                                            subgoal::study subgoal::figures)
add_library(subgoal::subgoal ALIAS subgoal_all)
if(SUBGOAL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SUBGOAL_BUILD_DOCS)
  enable_testing()
  add_subdirectory(docs/examples)
endif()
if(SUBGOAL_INSTALL)
  include(cmake/install.cmake)
endif()
