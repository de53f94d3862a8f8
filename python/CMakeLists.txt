# python: the `kinedex` module (pybind11), a thin binding of the libraries. Installed into
# Python's platform library directory under the prefix; tests/python drives it.
add_compile_options(${KINEDEX_FRONT_END_OPTIMIZATION})
pybind11_add_module(kinedex_python kinedex_module.cpp convert.cpp bind_names.cpp bind_motion.cpp bind_patterns.cpp bind_index.cpp bind_replay.cpp)
set_target_properties(kinedex_python PROPERTIES OUTPUT_NAME kinedex LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_compile_definitions(kinedex_python PRIVATE KINEDEX_VERSION="${PROJECT_VERSION}")
target_link_libraries(kinedex_python PRIVATE kinedex_core kinedex_stream kinedex_drivers)
# Where `import kinedex` finds it under the install prefix (Debian: lib/python3/dist-packages).
set(KINEDEX_PYTHON_INSTALL_DIR "" CACHE PATH "Install directory of the Python module (empty: Python's, below the prefix)")
if(NOT KINEDEX_PYTHON_INSTALL_DIR)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c
                          "import sysconfig; s = 'deb_system' if 'deb_system' in sysconfig.get_scheme_names() else 'posix_prefix'; print(sysconfig.get_path('platlib', s, vars={'platbase': '', 'base': ''}).lstrip('/'))"
                  OUTPUT_VARIABLE python_dir OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(KINEDEX_PYTHON_INSTALL_DIR ${python_dir} CACHE PATH "Install directory of the Python module" FORCE)
endif()
install(TARGETS kinedex_python LIBRARY DESTINATION ${KINEDEX_PYTHON_INSTALL_DIR})
# One batch (KINEDEX_UNITY_BUILD).
set_target_properties(kinedex_python PROPERTIES UNITY_BUILD ${KINEDEX_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE 7)
