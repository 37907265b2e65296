# The Python module (docs/PYTHON.md): a pure-Python package `fssim` over the compiled extension
# `fssim._fssim` (pybind11), for Debian's python3 (/usr/bin/python3; another interpreter with
# -DPython3_EXECUTABLE=...). Built when pybind11 and numpy are found for that interpreter;
# otherwise configuration goes on without it and says what to install.
#
# Build tree: build/python/fssim/ holds the package (PYTHONPATH=build/python).
# Install:    `cmake --install build` puts the package, with models/ and scenarios/ inside it,
#             into FSSIM_PYTHON_INSTALL_DIR (default: the interpreter's site-packages, relative
#             to the prefix: lib/python3.X/dist-packages on Debian).

if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  # Debian's interpreter, where python3-pybind11 and python3-numpy are installed (a pyenv or
  # virtualenv python3 first on PATH would otherwise be picked).
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the fssim module")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)

set(fssim_py_missing)
if(NOT Python3_Interpreter_FOUND OR NOT Python3_Development.Module_FOUND)
  list(APPEND fssim_py_missing "python3-dev")
endif()
if(Python3_Interpreter_FOUND)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy" RESULT_VARIABLE rc
                  OUTPUT_QUIET ERROR_QUIET)
  if(NOT rc EQUAL 0)
    list(APPEND fssim_py_missing "python3-numpy")
  endif()
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  list(APPEND fssim_py_missing "pybind11-dev" "python3-pybind11")
endif()
if(fssim_py_missing)
  list(JOIN fssim_py_missing " " pkgs)
  message(STATUS "fssim Python module: NOT built (for ${Python3_EXECUTABLE}): install the Debian "
                 "package(s) ${pkgs} (scripts/install-deps.sh), or -DFSSIM_BUILD_PYTHON=OFF")
  return()
endif()
message(STATUS "fssim Python module: built for ${Python3_EXECUTABLE} (Python "
               "${Python3_VERSION}, pybind11 ${pybind11_VERSION}); PYTHONPATH="
               "${CMAKE_CURRENT_BINARY_DIR}")

# The library parts are linked into a shared module: position-independent code, without
# semantic interposition (so the parts' own calls still inline as in the executables).
set(fssim_py_libs ${FSSIM_ALL_PARTS})
# ... and the static libraries they link that are not parts.
foreach(lib fssim_version)
  if(TARGET ${lib})
    list(APPEND fssim_py_libs ${lib})
  endif()
endforeach()
set_target_properties(${fssim_py_libs} PROPERTIES POSITION_INDEPENDENT_CODE ON)
foreach(p ${fssim_py_libs})
  target_compile_options(${p} PRIVATE -fno-semantic-interposition)
endforeach()

set(pkg_dir ${CMAKE_CURRENT_BINARY_DIR}/fssim)
file(GLOB ext_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(_fssim MODULE ${ext_srcs})
target_include_directories(_fssim PRIVATE ${PROJECT_SOURCE_DIR}/sim ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(_fssim PRIVATE ${FSSIM_ALL_PARTS})
set_target_properties(_fssim PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${pkg_dir})

# The pure-Python files, copied beside the extension.
file(GLOB py_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fssim/*.py)
set(py_outs)
foreach(f ${py_srcs})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${pkg_dir}/${name} DEPENDS ${f}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${pkg_dir}/${name}
                     COMMENT "fssim Python package: ${name}" VERBATIM)
  list(APPEND py_outs ${pkg_dir}/${name})
endforeach()
add_custom_target(fssim_python ALL DEPENDS ${py_outs} _fssim)

# --- Install: the package and the shipped files it runs from ------------------------------------
# Default: the interpreter's site-packages relative to the install prefix, so that
# `cmake --install build` (prefix /usr/local) reaches Debian's /usr/local/lib/python3.X/
# dist-packages and `--prefix P` puts the package under P (P/lib/python3.X/dist-packages).
execute_process(
  COMMAND ${Python3_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_paths()['platlib'])"
  OUTPUT_VARIABLE py_site OUTPUT_STRIP_TRAILING_WHITESPACE)
cmake_path(IS_PREFIX CMAKE_INSTALL_PREFIX "${py_site}" NORMALIZE py_site_under_prefix)
if(py_site_under_prefix)
  file(RELATIVE_PATH py_site_rel ${CMAKE_INSTALL_PREFIX} ${py_site})
else()
  set(py_site_rel lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages)
endif()
set(FSSIM_PYTHON_INSTALL_DIR "${py_site_rel}" CACHE PATH
    "Folder the fssim package is installed into (relative: under CMAKE_INSTALL_PREFIX)")
install(TARGETS _fssim LIBRARY DESTINATION ${FSSIM_PYTHON_INSTALL_DIR}/fssim COMPONENT python)
install(FILES ${py_srcs} DESTINATION ${FSSIM_PYTHON_INSTALL_DIR}/fssim COMPONENT python)
# models/ and scenarios/ inside the package: found by the data-folder lookup from the module's
# own location (fssim/util/data_paths.hpp).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/models ${PROJECT_SOURCE_DIR}/scenarios
        DESTINATION ${FSSIM_PYTHON_INSTALL_DIR}/fssim COMPONENT python)

# --- Tests: pytest, one ctest entry per test file -----------------------------------------------
if(FSSIM_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest" RESULT_VARIABLE rc
                  OUTPUT_QUIET ERROR_QUIET)
  if(NOT rc EQUAL 0)
    message(STATUS "fssim Python tests: NOT registered: install the Debian package python3-pytest")
    return()
  endif()
  file(GLOB py_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  # Under AddressSanitizer (scripts/test-sanitize.sh) the module's ASan runtime must be the
  # first library of the (uninstrumented, C) interpreter: preloaded, with libstdc++, whose
  # __cxa_throw ASan must find at start-up to intercept C++ exceptions. Leak checking is off for
  # these tests only, since CPython keeps its own allocations to the end by design; the
  # instrumented code runs slower, so the time limit is longer.
  set(py_env "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}" "FSSIM_DATA_DIR=${PROJECT_SOURCE_DIR}"
             "FSSIM_BINARY=$<TARGET_FILE:fssim>" "FSSIM_BUILD_DIR=${PROJECT_BINARY_DIR}"
             "FSSIM_CMAKE=${CMAKE_COMMAND}" "MPLBACKEND=Agg")
  set(py_timeout 600)
  if(FSSIM_SANITIZE MATCHES "address" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    set(preload "")
    foreach(lib libasan.so libstdc++.so)
      execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=${lib}
                      OUTPUT_VARIABLE path OUTPUT_STRIP_TRAILING_WHITESPACE)
      if(NOT IS_ABSOLUTE "${path}" OR NOT EXISTS "${path}")
        message(FATAL_ERROR "the Python tests under ASan preload ${lib}: "
                            "${CMAKE_CXX_COMPILER} -print-file-name does not find it")
      endif()
      string(APPEND preload " ${path}")
    endforeach()
    string(STRIP "${preload}" preload)
    list(APPEND py_env "LD_PRELOAD=${preload}" "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
    set(py_timeout 1800)
  endif()
  foreach(t ${py_tests})
    get_filename_component(tname ${t} NAME_WE)
    add_test(NAME python.${tname}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(python.${tname} PROPERTIES TIMEOUT ${py_timeout} ENVIRONMENT "${py_env}")
  endforeach()
endif()
