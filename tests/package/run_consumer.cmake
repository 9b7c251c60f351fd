# Installs the build tree into a fresh temporary prefix, then configures, builds
# and runs tests/package/consumer against it with find_package(granmix).
file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
execute_process(COMMAND ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}"
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "install into ${prefix} failed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S "${CONSUMER_DIR}" -B "${WORK_DIR}/build"
                        -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring the consumer failed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build "${WORK_DIR}/build" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building the consumer failed")
endif()
execute_process(COMMAND "${WORK_DIR}/build/granmix_consumer" RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message(STATUS "${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the consumer failed (${rc})")
endif()
# The Python package installed under the same prefix imports with PYTHONPATH set.
if(PYTHON)
  file(GLOB_RECURSE installed_init "${prefix}/*__init__.py")
  list(FILTER installed_init INCLUDE REGEX "/granmix/__init__.py$")
  if(NOT installed_init)
    message(FATAL_ERROR "the Python package was not installed under ${prefix}")
  endif()
  list(GET installed_init 0 init)
  get_filename_component(pkg "${init}" DIRECTORY)
  get_filename_component(site "${pkg}" DIRECTORY)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${site} ${PYTHON} -c
                          "import granmix, sys; s = granmix.steady_state(granmix.EnergyBalance(granmix.Mixture(), 0.1, granmix.Restitution(1.0), granmix.Driving(1.0, 25.0), granmix.ContactValues())); sys.exit(0 if abs(s.T_S - 25.0) < 1e-12 and granmix.__file__.startswith('${site}') else 1)"
                  RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "the installed Python package does not work (PYTHONPATH=${site})")
  endif()
  message(STATUS "installed Python package works from ${site}")
endif()
