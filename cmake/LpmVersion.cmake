# Records the git revision at configure time (and again at build time via a custom target),
# so every snapshot names the code that wrote it.
find_package(Git QUIET)
set(LPM_GIT_REVISION "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --abbrev=12
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    OUTPUT_VARIABLE LPM_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT LPM_GIT_REVISION)
    set(LPM_GIT_REVISION "unknown")
  endif()
endif()
