# Packaging tests: a consumer project built against the installed package (find_package), and one
# that adds the source tree with add_subdirectory. Both configure, build and run a small program.
set(prefix ${CMAKE_CURRENT_BINARY_DIR}/install-prefix)
add_test(NAME packaging.install
         COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${prefix})
set_tests_properties(packaging.install PROPERTIES FIXTURES_SETUP subgoal_installed LABELS packaging)

add_test(NAME packaging.find_package
         COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 ${CMAKE_CURRENT_BINARY_DIR}/consumer-build --build-generator ${CMAKE_GENERATOR}
                 --build-options -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release
                 -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
                 --test-command consumer)
set_tests_properties(packaging.find_package PROPERTIES FIXTURES_REQUIRED subgoal_installed LABELS packaging
                     TIMEOUT 900 ENVIRONMENT CMAKE_BUILD_PARALLEL_LEVEL=2)

add_test(NAME packaging.find_package_core_only
         COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/core-consumer
                 ${CMAKE_CURRENT_BINARY_DIR}/core-consumer-build --build-generator ${CMAKE_GENERATOR}
                 --build-options -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release
                 -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
                 --test-command core_consumer)
set_tests_properties(packaging.find_package_core_only PROPERTIES FIXTURES_REQUIRED subgoal_installed
                     LABELS packaging TIMEOUT 900 ENVIRONMENT CMAKE_BUILD_PARALLEL_LEVEL=2)

add_test(NAME packaging.add_subdirectory
         COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/subdirectory
                 ${CMAKE_CURRENT_BINARY_DIR}/subdirectory-build --build-generator ${CMAKE_GENERATOR}
                 --build-target consumer
                 --build-options -DSUBGOAL_SOURCE_DIR=${PROJECT_SOURCE_DIR} -DCMAKE_BUILD_TYPE=Release
                 -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
                 --test-command consumer)
set_tests_properties(packaging.add_subdirectory PROPERTIES LABELS packaging TIMEOUT 1200
                     ENVIRONMENT CMAKE_BUILD_PARALLEL_LEVEL=2)
