# granmix_add_library(<component> <sources...>): the library granmix_<component>, exported
# as granmix::<component>, public headers in include/, C++20, the warning policy,
# installed into the granmixTargets export set.
function(granmix_add_library component)
  set(target granmix_${component})
  add_library(${target} ${ARGN})
  add_library(granmix::${component} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${component} OUTPUT_NAME ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_20)
  # granmix never reads errno from libm: let sqrt compile to one instruction.
  target_compile_options(${target} PRIVATE -fno-math-errno)
  granmix_set_warnings(${target})
  install(TARGETS ${target} EXPORT granmixTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/granmix DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
