# Python bindings: a pybind11 module `granmix._granmix` and the thin package `granmix`,
# built against /usr/bin/python3 (pass -DPython3_EXECUTABLE=/usr/bin/python3).
find_package(Python3 COMPONENTS Interpreter Development REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

# NO_EXTRAS: no LTO (its linker notes would trip -Werror builds) and no stripping.
pybind11_add_module(_granmix MODULE NO_EXTRAS src/module.cpp src/workflows_bindings.cpp)
target_link_libraries(_granmix PRIVATE granmix::theory granmix::sim granmix::fitting granmix::workflows)
granmix_set_warnings(_granmix)
# The build tree holds an importable package: build/python/granmix/{__init__.py, _granmix*.so}.
set(GRANMIX_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
set_target_properties(_granmix PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${GRANMIX_PYTHON_DIR}/granmix)
configure_file(granmix/__init__.py ${GRANMIX_PYTHON_DIR}/granmix/__init__.py COPYONLY)
configure_file(granmix/results.py ${GRANMIX_PYTHON_DIR}/granmix/results.py COPYONLY)

# Installed relative to the prefix where /usr/bin/python3 looks: lib/pythonX.Y/dist-packages on
# Debian (found on sys.path for the /usr/local prefix), site-packages elsewhere. For another
# prefix, add <prefix>/lib/pythonX.Y/dist-packages to PYTHONPATH. GRANMIX_PYTHON_INSTALL_DIR overrides.
if(NOT GRANMIX_PYTHON_INSTALL_DIR)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c
    "import sys; v = 'python%d.%d' % sys.version_info[:2]; print('lib/%s/%s' % (v, 'dist-packages' if any(p.endswith('dist-packages') for p in sys.path) else 'site-packages'))"
    OUTPUT_VARIABLE GRANMIX_PYTHON_INSTALL_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
install(TARGETS _granmix LIBRARY DESTINATION ${GRANMIX_PYTHON_INSTALL_DIR}/granmix)
install(FILES granmix/__init__.py granmix/results.py DESTINATION ${GRANMIX_PYTHON_INSTALL_DIR}/granmix)
