# Generates granmix_build_info.cpp at *build* time, so the recorded git revision
# follows new commits without re-running CMake. The file is rewritten only when
# the revision changes, so an unchanged tree rebuilds nothing.
set(GRANMIX_BUILD_INFO_CPP ${PROJECT_BINARY_DIR}/generated/granmix_build_info.cpp)
add_custom_target(granmix_build_info
  COMMAND ${CMAKE_COMMAND}
          -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUTPUT=${GRANMIX_BUILD_INFO_CPP}
          -DVERSION=${PROJECT_VERSION}
          -P ${PROJECT_SOURCE_DIR}/cmake/WriteBuildInfo.cmake
  BYPRODUCTS ${GRANMIX_BUILD_INFO_CPP}
  COMMENT "Recording the git revision")
