# One doctest executable per module, discovered by CTest. Slow statistical tests carry the
# doctest test-suite "slow"; `ctest -LE slow` skips them, CI runs everything.
find_package(doctest REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(fmt REQUIRED)
include(doctest)

add_library(subgoal_test_main STATIC test_main.cpp)
target_link_libraries(subgoal_test_main PUBLIC doctest::doctest)

# The golden reference run of an independent implementation (tests/golden/README.md).
set(SUBGOAL_GOLDEN_DIR "${PROJECT_SOURCE_DIR}/tests/golden")

function(subgoal_test_suite name)
  file(GLOB suite_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  if(NOT suite_sources)
    return()
  endif()
  add_executable(test_${name} ${suite_sources})
  target_link_libraries(test_${name} PRIVATE subgoal_test_main ${ARGN} nlohmann_json::nlohmann_json
                        subgoal_warnings)
  target_compile_definitions(test_${name} PRIVATE
    SUBGOAL_GOLDEN_DIR="${SUBGOAL_GOLDEN_DIR}"
    SUBGOAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # A case with nothing to test here (a missing CPU feature) prints "SUBGOAL_SKIP:" and CTest
  # reports it as skipped, not passed.
  doctest_discover_tests(test_${name} ADD_LABELS 1 PROPERTIES TIMEOUT 600 SKIP_REGULAR_EXPRESSION "SUBGOAL_SKIP: ")
endfunction()

subgoal_test_suite(core subgoal::core)
subgoal_test_suite(continuous subgoal::continuous subgoal::study)
subgoal_test_suite(baselines subgoal::baselines)
subgoal_test_suite(options subgoal::options subgoal::baselines)
subgoal_test_suite(study subgoal::study subgoal::baselines)
subgoal_test_suite(figures subgoal::figures)
if(SUBGOAL_BUILD_APPS)
  subgoal_test_suite(apps subgoal_cli)
  add_subdirectory(fuzz)
  # The HTML reports of compare and train in a real browser (headless Chromium; skipped, exit 77,
  # when none is installed - .ci/deps installs it).
  add_test(NAME apps.report_in_chromium
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/apps/report_in_browser.py $<TARGET_FILE:subgoal>
                   ${CMAKE_CURRENT_BINARY_DIR}/report-in-chromium)
  set_tests_properties(apps.report_in_chromium PROPERTIES LABELS apps SKIP_RETURN_CODE 77 TIMEOUT 600)
  # The paper-results page's analysis scripts (docs/scripts) on a reduced run.
  add_test(NAME docs.paper_scripts
           COMMAND sh ${PROJECT_SOURCE_DIR}/docs/scripts/run_all.sh
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(docs.paper_scripts PROPERTIES LABELS "docs;slow" TIMEOUT 600
                       ENVIRONMENT "SUBGOAL=$<TARGET_FILE:subgoal>;OUT=${CMAKE_CURRENT_BINARY_DIR}/paper-scripts;SCALE=small")
  # The measured numbers of the docs (docs/testing.md, "Numbers in the docs"): every documented
  # subgoal command of the measured pages still parses, the slow pages name the commit they were
  # measured on, and the quick tables (paper-results Figures 5 and 8, relative-novelty, q-cut, the
  # 1999 goal sweep, held-out's touching doorways) are rerun in full and compared with the pages
  # line by line.
  add_test(NAME docs.numbers
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/docs/scripts/check_doc_numbers.py $<TARGET_FILE:subgoal>
                   ${CMAKE_CURRENT_BINARY_DIR}/doc-numbers
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # slow: it reruns tables through the CLI, several times slower under the sanitizer builds of
  # .ci/run stages 3-4 (a clang run timed out at 300 s); the README test command runs it.
  set_tests_properties(docs.numbers PROPERTIES LABELS "docs;slow" TIMEOUT 900)
  # The script-generated tables of slow pages (held-out's pooled table, the sources overview),
  # rerun in full (about 3 min on 2 cores) and compared the same way.
  add_test(NAME docs.numbers_slow
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/docs/scripts/check_doc_numbers.py $<TARGET_FILE:subgoal>
                   ${CMAKE_CURRENT_BINARY_DIR}/doc-numbers-slow --only=slow
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(docs.numbers_slow PROPERTIES LABELS "docs;slow" TIMEOUT 900)
endif()

add_subdirectory(packaging)

# The guard of the suite itself: every CTest entry of a doctest binary selects exactly one case, and
# every case has one entry (a ';' or ',' in a case name once made entries that ran nothing).
add_test(NAME ctest.every_entry_runs_one_case
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_ctest_entries.py ${PROJECT_BINARY_DIR}
                 ${CMAKE_CTEST_COMMAND})
set_tests_properties(ctest.every_entry_runs_one_case PROPERTIES LABELS meta TIMEOUT 300)
# No function in apps/ over 150 lines (docs/design.md, "The command layer").
add_test(NAME meta.function_length COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_function_length.py
                                           ${PROJECT_SOURCE_DIR} 150)
set_tests_properties(meta.function_length PROPERTIES LABELS meta TIMEOUT 60)

# The Python module's tests (pytest through CTest; exit code 5, "no tests collected", fails too).
if(SUBGOAL_BUILD_APPS AND SUBGOAL_PYTHON_AVAILABLE)
  add_test(NAME python.pytest
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${SUBGOAL_PYTHON_PATH} SUBGOAL_CLI=$<TARGET_FILE:subgoal>
                   ${SUBGOAL_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.pytest PROPERTIES LABELS python TIMEOUT 300)
  # The typed stubs (apps/python/make_stubs.py): mypy accepts the tutorial and the examples and
  # rejects a misuse; no signature shows pybind11's `handle`. Skipped without python3-mypy.
  add_test(NAME python.typecheck
           COMMAND ${SUBGOAL_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/typecheck.py ${SUBGOAL_PYTHON_PATH})
  set_tests_properties(python.typecheck PROPERTIES LABELS python TIMEOUT 300 SKIP_RETURN_CODE 77)
  # `pip install .` into a fresh venv (reusing this build tree), then the tutorial from the venv,
  # and a wheel by `python3 -m build --no-isolation --wheel` (tests/packaging/pip_install.py).
  add_test(NAME packaging.pip_install
           COMMAND ${SUBGOAL_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/packaging/pip_install.py ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/pip-install)
  set_tests_properties(packaging.pip_install PROPERTIES LABELS "packaging;python" TIMEOUT 900 RESOURCE_LOCK subgoal_build_tree)
endif()

if(SUBGOAL_BUILD_APPS AND TARGET test_apps)
  # The reliability tests also run the real binary (stdout to /dev/full, kill -9 of a sweep).
  target_compile_definitions(test_apps PRIVATE SUBGOAL_CLI_BINARY="$<TARGET_FILE:subgoal>")
  add_dependencies(test_apps subgoal)
  # With MPI in the build, tests/apps/test_mpi.cpp also runs `mpirun -np 2` (doctest suite and
  # CTest label "mpi"; absent when MPI is not built).
  if(SUBGOAL_MPI_ENABLED)
    target_compile_definitions(test_apps PRIVATE SUBGOAL_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  endif()
endif()
