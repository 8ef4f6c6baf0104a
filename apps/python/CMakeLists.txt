# The Python module `subgoal`: a thin pybind11 layer (_subgoal) over the C++ API plus a small
# pure-Python part (the Gymnasium-style options wrapper and the Python episode loop). The package
# is assembled in ${CMAKE_CURRENT_BINARY_DIR}/subgoal, so `PYTHONPATH=build/apps/python` imports it.
# Debian's python3 is the one python3-numpy and python3-pytest install into; prefer it over other
# interpreters on PATH (pyenv and the like). Override with -DPython3_EXECUTABLE=...
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
if(Python3_FOUND AND Python3_NumPy_FOUND)
  set(PYBIND11_FINDPYTHON ON)  # pybind11 reuses the Python3 found above
  find_package(pybind11 CONFIG)
endif()
if(NOT Python3_FOUND OR NOT Python3_NumPy_FOUND OR NOT pybind11_FOUND)
  message(STATUS "subgoal: Python module not built (needs python3-dev, python3-numpy, pybind11-dev)")
  set(SUBGOAL_PYTHON_AVAILABLE OFF CACHE INTERNAL "")
  return()
endif()
# Read by tests/ and docs/examples/ to register the Python tests.
set(SUBGOAL_PYTHON_AVAILABLE ON CACHE INTERNAL "")
set(SUBGOAL_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "")
set(SUBGOAL_PYTHON_PATH ${CMAKE_CURRENT_BINARY_DIR} CACHE INTERNAL "")

set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/subgoal)
pybind11_add_module(subgoal_python MODULE bind_module.cpp bind_common.cpp bind_envs.cpp bind_sources.cpp bind_options.cpp)
set_target_properties(subgoal_python PROPERTIES OUTPUT_NAME _subgoal LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(subgoal_python PRIVATE subgoal::core subgoal::baselines subgoal::options
                      Python3::NumPy fmt::fmt subgoal_warnings)
target_compile_definitions(subgoal_python PRIVATE SUBGOAL_VERSION="${PROJECT_VERSION}")

# The pure-Python files are copied beside the extension at build time.
file(GLOB python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/subgoal/*.py)
foreach(source ${python_sources})
  get_filename_component(name ${source} NAME)
  add_custom_command(OUTPUT ${package_dir}/${name} COMMAND ${CMAKE_COMMAND} -E copy ${source} ${package_dir}/${name}
                     DEPENDS ${source} COMMENT "subgoal: copying ${name}")
  list(APPEND python_outputs ${package_dir}/${name})
endforeach()
add_custom_target(subgoal_python_files ALL DEPENDS ${python_outputs})
add_dependencies(subgoal_python subgoal_python_files)

# Typed (PEP 561): py.typed, and the stub of the extension written by mypy's stubgen from the
# module's signatures (Debian: python3-mypy; make_stubs.py); the pure-Python files carry their own
# annotations.
# subgoal_python_package is the whole package: `pip install .` (setup.py) builds this target.
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import mypy.stubgen" RESULT_VARIABLE stubgen_missing
                OUTPUT_QUIET ERROR_QUIET)
set(SUBGOAL_PYTHON_STUBS OFF CACHE INTERNAL "")
set(package_outputs ${package_dir}/py.typed)
add_custom_command(OUTPUT ${package_dir}/py.typed COMMAND ${CMAKE_COMMAND} -E touch ${package_dir}/py.typed
                   DEPENDS subgoal_python COMMENT "subgoal: py.typed")
if(stubgen_missing EQUAL 0)
  set(SUBGOAL_PYTHON_STUBS ON CACHE INTERNAL "")
  add_custom_command(
    OUTPUT ${package_dir}/_subgoal.pyi
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/make_stubs.py ${CMAKE_CURRENT_BINARY_DIR}
    DEPENDS subgoal_python subgoal_python_files ${CMAKE_CURRENT_SOURCE_DIR}/make_stubs.py
    COMMENT "subgoal: typed stubs (stubgen)")
  list(APPEND package_outputs ${package_dir}/_subgoal.pyi)
else()
  message(STATUS "subgoal: no typed stubs for the Python module (needs python3-mypy for stubgen)")
endif()
add_custom_target(subgoal_python_package ALL DEPENDS ${package_outputs})

# `cmake --install` puts the package into SUBGOAL_PYTHON_INSTALL_DIR (relative to the prefix):
# by default lib/python3.X/dist-packages, which Debian's python3 searches under /usr/local (the
# default prefix); with another prefix, add <prefix>/lib/python3.X/dist-packages to PYTHONPATH.
set(SUBGOAL_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages" CACHE STRING
    "Where `cmake --install` puts the Python package subgoal, relative to the install prefix")
if(SUBGOAL_INSTALL)
  install(TARGETS subgoal_python LIBRARY DESTINATION ${SUBGOAL_PYTHON_INSTALL_DIR}/subgoal)
  install(FILES ${python_sources} ${package_outputs} DESTINATION ${SUBGOAL_PYTHON_INSTALL_DIR}/subgoal)
endif()
