# Run at build time (cmake -P): writes OUT from IN with the git revision of SRC_DIR, only when its
# text changes (configure_file leaves an identical file untouched, so nothing recompiles).
# Revision: the 12-digit abbreviated commit, "-dirty" when tracked files differ from it;
# "unknown" outside a git checkout.
execute_process(
  COMMAND git -C "${SRC_DIR}" rev-parse --short=12 HEAD
  OUTPUT_VARIABLE FSSIM_GIT_REVISION
  OUTPUT_STRIP_TRAILING_WHITESPACE
  ERROR_QUIET
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR FSSIM_GIT_REVISION STREQUAL "")
  set(FSSIM_GIT_REVISION "unknown")
else()
  execute_process(
    COMMAND git -C "${SRC_DIR}" status --porcelain --untracked-files=no
    OUTPUT_VARIABLE changes
    ERROR_QUIET)
  if(NOT changes STREQUAL "")
    set(FSSIM_GIT_REVISION "${FSSIM_GIT_REVISION}-dirty")
  endif()
endif()
configure_file("${IN}" "${OUT}" @ONLY)
