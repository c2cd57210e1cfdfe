# The git revision is refreshed on every build (not only at configure time), so every snapshot
# names the code that wrote it. Targets that need it depend on lpm_git_revision and include
# "GitRevision.hpp" from ${LPM_GENERATED_DIR}.
set(LPM_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${LPM_GENERATED_DIR})
add_custom_target(lpm_git_revision
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUTPUT=${LPM_GENERATED_DIR}/GitRevision.hpp
          -P ${CMAKE_SOURCE_DIR}/cmake/WriteVersion.cmake
  BYPRODUCTS ${LPM_GENERATED_DIR}/GitRevision.hpp
  COMMENT "Recording git revision")
