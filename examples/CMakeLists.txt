# The examples, built as other projects would build them (tests of the package):
#   Package.install       cmake --install, then examples/embed with find_package, and
#                         examples/count_feature with find_package(kinedex COMPONENTS offline)
#   Package.subdirectory  examples/embed with kinedex's tree as a subdirectory
#   Package.pkg-config    examples/embed/main.cpp compiled with kinedex.pc's and kinedex-drivers.pc's
#                         flags, examples/count_feature with kinedex-offline.pc's
#   Package.headers       each installed public header compiled on its own (examples/headers)
#   Package.python        the Python module from the install (tests/python/test_module.py)
#   Package.pip           pip install . and a wheel from the checkout (tests/python/test_pip.sh)
# Each runs the example on a sim session with a learned pattern; it must fire what
# `kinedex replay` fires.
set(consumer_test ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh)
set(prefix ${CMAKE_CURRENT_BINARY_DIR}/prefix)
foreach(mode install subdirectory pkg-config headers)
  add_test(NAME Package.${mode}
           COMMAND bash ${consumer_test} ${mode} ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/${mode} ${prefix} $<TARGET_FILE:kinedex>)
endforeach()
# The installed package is shared by two of them; the subdirectory build is a whole build.
set_tests_properties(Package.install PROPERTIES FIXTURES_SETUP kinedex_installed)
set_tests_properties(Package.pkg-config Package.headers PROPERTIES FIXTURES_REQUIRED kinedex_installed)
# Started early where ctest has no timings (the headers and pkg-config builds take minutes
# beside the other tests; tests/CMakeLists.txt says why for the pages' tests).
set_tests_properties(Package.install Package.pkg-config Package.headers PROPERTIES COST 100)
set_tests_properties(Package.subdirectory PROPERTIES RUN_SERIAL TRUE TIMEOUT 1200)

# The Python module from the same install, against the command (tests/python).
if(TARGET kinedex_python)
  add_test(NAME Package.python
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${prefix}/${KINEDEX_PYTHON_INSTALL_DIR}
                   ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/python/test_module.py $<TARGET_FILE:kinedex>
                   ${CMAKE_CURRENT_BINARY_DIR}/python)
  set_tests_properties(Package.python PROPERTIES FIXTURES_REQUIRED kinedex_installed)
  # pip install . and a wheel from the checkout, reusing this build (tests/python/test_pip.sh).
  add_test(NAME Package.pip
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/python/test_pip.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
                   $<TARGET_FILE:kinedex> ${CMAKE_CURRENT_BINARY_DIR}/pip)
  set_tests_properties(Package.pip PROPERTIES FAIL_REGULAR_EXPRESSION "FAILED" TIMEOUT 600 RUN_SERIAL TRUE)
endif()
