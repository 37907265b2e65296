cmake_minimum_required(VERSION 3.22)
project(fssim VERSION 0.1.0 LANGUAGES C CXX)

# --- Build settings -----------------------------------------------------------------------------
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
option(FSSIM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FSSIM_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(FSSIM_BUILD_PYTHON
       "Build the Python module (python/) when pybind11 and numpy are found for Python3_EXECUTABLE"
       ON)
option(FSSIM_BUILD_FUZZ "Build the libFuzzer harnesses in fuzz/ (needs clang)" OFF)
set(FSSIM_SANITIZE "" CACHE STRING
    "Comma-separated sanitizers for every target, e.g. address,undefined (scripts/test-sanitize.sh)")
add_compile_options(-Wall -Wextra -Werror)
if(FSSIM_SANITIZE)
  # Undefined behaviour stops the program (no recovery), so a finding fails its test.
  add_compile_options(-fsanitize=${FSSIM_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${FSSIM_SANITIZE})
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC's documented false positives under -fsanitize (e.g. inside <regex>, <functional>).
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
  if(FSSIM_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
endif()

include(GNUInstallDirs)

# --- Dependencies: each missing one stops configuration with the Debian package to install ------
include(cmake/FssimDeps.cmake)
find_package(Threads REQUIRED)
fssim_require(mujoco mujoco::mujoco libmujoco-dev)
fssim_require(Eigen3 Eigen3::Eigen libeigen3-dev)
fssim_require(yaml-cpp yaml-cpp libyaml-cpp-dev)
fssim_require(CLI11 CLI11::CLI11 libcli11-dev)
fssim_require(fmt fmt::fmt libfmt-dev)
fssim_require(nlohmann_json nlohmann_json::nlohmann_json nlohmann-json3-dev)
fssim_require(Ceres Ceres::ceres libceres-dev)
fssim_require(PNG PNG::PNG libpng-dev)
find_library(OSMESA_LIBRARY OSMesa)
find_path(OSMESA_INCLUDE_DIR GL/osmesa.h)
if(NOT OSMESA_LIBRARY OR NOT OSMESA_INCLUDE_DIR)
  message(FATAL_ERROR "OSMesa not found: install the Debian package libosmesa6-dev "
                      "(scripts/install-deps.sh installs everything)")
endif()

# --- Library parts: one static library per folder of sim/ ---------------------------------------
# fssim_part_in(NAME DIR DEPS...) builds sim/DIR/*.cpp into fssim_NAME; fssim_part(NAME DEPS...)
# is fssim_part_in(NAME NAME DEPS...).
function(fssim_part_in name dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/sim/${dir}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  add_library(fssim_${name} STATIC ${srcs})
  target_include_directories(fssim_${name}
                             PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                             PRIVATE ${PROJECT_SOURCE_DIR}/sim)
  target_link_libraries(fssim_${name} PUBLIC ${ARGN})
endfunction()
function(fssim_part name)
  fssim_part_in(${name} ${name} ${ARGN})
endfunction()

# Provenance: the git revision, captured at build time into the one-file library fssim_version
# (rewritten only when the revision changes: a commit recompiles that file alone).
set(FSSIM_VERSION_CPP ${PROJECT_BINARY_DIR}/generated/version_info.cpp)
add_custom_target(fssim_git_revision
  COMMAND ${CMAKE_COMMAND} -DSRC_DIR=${PROJECT_SOURCE_DIR} -DFSSIM_VERSION=${PROJECT_VERSION}
          -DIN=${PROJECT_SOURCE_DIR}/cmake/version_info.cpp.in -DOUT=${FSSIM_VERSION_CPP}
          -P ${PROJECT_SOURCE_DIR}/cmake/FssimGitRevision.cmake
  BYPRODUCTS ${FSSIM_VERSION_CPP}
  VERBATIM)
add_library(fssim_version STATIC ${FSSIM_VERSION_CPP})
add_dependencies(fssim_version fssim_git_revision)

# Layers: util < model < {dynamics, devices} < scenario (pure description) < reactionless
# (planner, `reactionless:` section) < control (closed loops, `control:` section), twin_config
# (the twin's `twin:` section, sim/twin/config: a pure description) < sections (the one set of
# every part's scenario sections) < simulation (compiled model run, step API, runner, outputs)
# < {render, compare, calibrate, twin, view} < jobs (a run's outputs and renders; the compare,
# reactionless and calibrate jobs the CLI and Python adapt) < sweep (many runs) < lab (the logs
# of real floats: docs/LAB_LOGS.md) < replay (a log run again beside the model: docs/REPLAY.md).
set(FSSIM_PARTS util model dynamics devices scenario reactionless control twin_config sections
                simulation render compare calibrate twin view jobs sweep lab replay)
fssim_part(util fssim_version mujoco::mujoco fmt::fmt nlohmann_json::nlohmann_json)
fssim_part(model fssim_util mujoco::mujoco Eigen3::Eigen yaml-cpp fmt::fmt nlohmann_json::nlohmann_json)
fssim_part(dynamics fssim_model)
fssim_part(devices fssim_model)
fssim_part(scenario fssim_devices)
fssim_part(reactionless fssim_scenario fssim_dynamics)
fssim_part(control fssim_scenario fssim_devices fssim_dynamics)
fssim_part_in(twin_config twin/config fssim_scenario)
fssim_part(sections fssim_reactionless fssim_control fssim_twin_config)
fssim_part(simulation fssim_scenario fssim_devices fssim_dynamics fssim_reactionless
                      fssim_control fssim_sections)
fssim_part(render fssim_model fssim_scenario ${OSMESA_LIBRARY} PNG::PNG)
if(TARGET fssim_render)
  target_include_directories(fssim_render PUBLIC $<BUILD_INTERFACE:${OSMESA_INCLUDE_DIR}>)
endif()
fssim_part(compare fssim_simulation fssim_render fssim_dynamics)
fssim_part(calibrate fssim_dynamics fssim_compare Ceres::ceres)  # compare: DisturbanceWrenches (table identification)
fssim_part(twin fssim_simulation fssim_twin_config)

# The viewer (fssim view, the live feed): JavaScript libraries inlined into its pages, read from
# the Debian packages at run time (paths fixed here), and cpp-httplib for --serve and the feed.
function(fssim_find_js var file dir package)
  find_file(${var} ${file} PATHS ${dir} NO_DEFAULT_PATH NO_CACHE)
  if(NOT ${var})
    message(FATAL_ERROR "${dir}/${file} not found: install the Debian package ${package} "
                        "(scripts/install-deps.sh installs everything)")
  endif()
  set(${var} ${${var}} PARENT_SCOPE)
endfunction()
fssim_find_js(FSSIM_THREE_JS three.min.js /usr/share/javascript/three libjs-three)
fssim_find_js(FSSIM_ORBIT_JS OrbitControls.js /usr/share/javascript/three/examples/js/controls
              libjs-three)
fssim_find_js(FSSIM_DYGRAPH_JS dygraph.min.js /usr/share/javascript/dygraphs libjs-dygraphs)
fssim_find_js(FSSIM_DYGRAPH_CSS dygraph.css /usr/share/javascript/dygraphs libjs-dygraphs)
file(READ ${FSSIM_THREE_JS} three_head LIMIT 4000000)
string(REGEX MATCH "REVISION=\"([0-9a-z]+)\"" _ "${three_head}")
set(FSSIM_THREE_VERSION "r${CMAKE_MATCH_1}")
file(READ ${FSSIM_DYGRAPH_JS} dygraph_head LIMIT 200)
string(REGEX MATCH "v([0-9.]+)/LICENSE" _ "${dygraph_head}")
set(FSSIM_DYGRAPH_VERSION "${CMAKE_MATCH_1}")
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB IMPORTED_TARGET cpp-httplib)
if(NOT HTTPLIB_FOUND)
  message(FATAL_ERROR "cpp-httplib not found: install the Debian package libcpp-httplib-dev "
                      "(scripts/install-deps.sh installs everything)")
endif()
fssim_part(view fssim_simulation fssim_render PkgConfig::HTTPLIB Threads::Threads)
if(TARGET fssim_view)
  target_compile_definitions(fssim_view PRIVATE
    FSSIM_THREE_JS="${FSSIM_THREE_JS}" FSSIM_ORBIT_JS="${FSSIM_ORBIT_JS}"
    FSSIM_DYGRAPH_JS="${FSSIM_DYGRAPH_JS}" FSSIM_DYGRAPH_CSS="${FSSIM_DYGRAPH_CSS}"
    FSSIM_THREE_VERSION="${FSSIM_THREE_VERSION}" FSSIM_DYGRAPH_VERSION="${FSSIM_DYGRAPH_VERSION}"
    FSSIM_VERSION="${PROJECT_VERSION}")
endif()
fssim_part(jobs fssim_simulation fssim_render fssim_compare fssim_reactionless fssim_calibrate)
fssim_part(sweep fssim_compare fssim_simulation fssim_dynamics)
# The lab logs (sim/lab, docs/LAB_LOGS.md): libpcap reads the packet captures of the lab network
# (`fssim log import float.pcap`).
pkg_check_modules(PCAP IMPORTED_TARGET libpcap)
if(NOT PCAP_FOUND)
  message(FATAL_ERROR "libpcap not found: install the Debian package libpcap-dev "
                      "(scripts/install-deps.sh installs everything)")
endif()
fssim_part(lab fssim_twin fssim_sweep PkgConfig::PCAP)
fssim_part(replay fssim_lab)

set(FSSIM_ALL_PARTS)
foreach(p ${FSSIM_PARTS})
  if(TARGET fssim_${p})
    list(APPEND FSSIM_ALL_PARTS fssim_${p})
  endif()
endforeach()

# --- The fssim command --------------------------------------------------------------------------
file(GLOB cli_srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/sim/cli/*.cpp)
add_executable(fssim ${cli_srcs})
target_include_directories(fssim PRIVATE ${PROJECT_SOURCE_DIR}/sim)
target_link_libraries(fssim PRIVATE ${FSSIM_ALL_PARTS} CLI11::CLI11)

# --- Install: the binary, headers, libraries, shipped models and scenarios, fssimConfig.cmake -----
include(cmake/FssimInstall.cmake)

# --- Tests: tests/PART/*.cpp become test_PART; tests/cli/cmd_NAME_test.cpp run the binary ---------
if(FSSIM_BUILD_TESTS)
  fssim_require(GTest GTest::gtest_main libgtest-dev)
  enable_testing()
  # The reactionless tests run their scenarios through the simulation.
  set(FSSIM_TEST_EXTRA_reactionless fssim_simulation)
  # The control tests run their scenarios through the simulation.
  set(FSSIM_TEST_EXTRA_control fssim_simulation)
  # ... the simulation's tests render what a run recorded, and the calibration's tests read the
  # campaign scenarios and emulate the motion capture.
  set(FSSIM_TEST_EXTRA_simulation fssim_render)
  set(FSSIM_TEST_EXTRA_calibrate fssim_scenario fssim_devices)
  include(GoogleTest)
  foreach(p ${FSSIM_PARTS} cli)
    file(GLOB tsrcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/${p}/*.cpp)
    if(tsrcs)
      add_executable(test_${p} ${tsrcs})
      target_include_directories(test_${p} PRIVATE ${PROJECT_SOURCE_DIR}/sim
                                                   ${PROJECT_SOURCE_DIR}/tests)
      # Tests (only tests and benchmarks) know the source tree: shipped models and scenarios.
      target_compile_definitions(test_${p} PRIVATE FSSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
      # A part's tests link that part (and what it depends on); cli tests link everything.
      if(TARGET fssim_${p})
        # A part's tests may run what it plugs into (FSSIM_TEST_EXTRA_<part>).
        target_link_libraries(test_${p} PRIVATE fssim_${p} ${FSSIM_TEST_EXTRA_${p}}
                                                GTest::gtest_main GTest::gmock)
      else()
        target_link_libraries(test_${p} PRIVATE ${FSSIM_ALL_PARTS} GTest::gtest_main GTest::gmock)
      endif()
      # Only the cli tests run the fssim binary: a part's tests build without it.
      if(p STREQUAL "cli")
        target_compile_definitions(test_${p} PRIVATE FSSIM_BINARY="$<TARGET_FILE:fssim>")
        add_dependencies(test_${p} fssim)
      endif()
      if(p STREQUAL "cli")
        # Tests whose name contains "Slurm" need a running cluster (scripts/test.sh starts one,
        # scripts/slurm-ci.sh) and skip themselves without one: label `slurm` (ctest -L slurm /
        # -LE slurm); a shorter timeout, since a job that never starts would wait to the end.
        gtest_discover_tests(test_${p} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                             TEST_FILTER "-*Slurm*"
                             DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600
                             ENVIRONMENT "FSSIM_DATA_DIR=${PROJECT_SOURCE_DIR}")
        gtest_discover_tests(test_${p} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                             TEST_FILTER "*Slurm*"
                             DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 240 LABELS slurm
                             ENVIRONMENT "FSSIM_DATA_DIR=${PROJECT_SOURCE_DIR}")
      else()
        gtest_discover_tests(test_${p} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                             DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600
                             ENVIRONMENT "FSSIM_DATA_DIR=${PROJECT_SOURCE_DIR}")
      endif()
    endif()
  endforeach()
  # The URDF export is checked against the analytic model's mass matrix
  # (tests/model/urdf_dynamics_test.cpp).
  if(TARGET test_model AND TARGET fssim_dynamics)
    target_link_libraries(test_model PRIVATE fssim_dynamics)
  endif()
endif()

# --- Fuzz harnesses: fuzz/NAME_fuzz.cpp become fuzz_NAME (scripts/fuzz.sh) ---------------------
if(FSSIM_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

# --- Benchmarks: bench/*.cpp become bench_NAME --------------------------------------------------
if(FSSIM_BUILD_BENCH)
  fssim_require(benchmark benchmark::benchmark libbenchmark-dev)
  file(GLOB bsrcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/*.cpp)
  foreach(b ${bsrcs})
    get_filename_component(bname ${b} NAME_WE)
    add_executable(bench_${bname} ${b})
    target_include_directories(bench_${bname} PRIVATE ${PROJECT_SOURCE_DIR}/sim)
    target_compile_definitions(bench_${bname} PRIVATE FSSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_link_libraries(bench_${bname} PRIVATE ${FSSIM_ALL_PARTS} benchmark::benchmark)
  endforeach()
endif()

# --- Python module: `import fssim` (python/, docs/PYTHON.md) -------------------------------------
if(FSSIM_BUILD_PYTHON)
  add_subdirectory(python)
endif()
