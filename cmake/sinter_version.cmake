# Writes OUT (the version header) from IN with the program version VERSION and the git commit of
# SOURCE_DIR ("unknown" outside a git checkout). Run at every build, so the commit is the one built;
# configure_file rewrites OUT only when its text changes, so an unchanged commit recompiles nothing.
set(SINTER_GIT_COMMIT "unknown")
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} -C ${SOURCE_DIR} rev-parse --short=12 HEAD
                  OUTPUT_VARIABLE commit RESULT_VARIABLE rc ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(rc EQUAL 0 AND commit)
    set(SINTER_GIT_COMMIT "${commit}")
    # Uncommitted changes to tracked files: the build is not exactly that commit.
    execute_process(COMMAND ${GIT_EXECUTABLE} -C ${SOURCE_DIR} diff --quiet HEAD --
                    RESULT_VARIABLE dirty ERROR_QUIET)
    if(NOT dirty EQUAL 0)
      set(SINTER_GIT_COMMIT "${commit}-dirty")
    endif()
  endif()
endif()
set(SINTER_VERSION "${VERSION}")
configure_file(${IN} ${OUT} @ONLY)
