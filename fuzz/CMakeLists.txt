# libFuzzer harnesses (scripts/fuzz.sh builds them with clang-14 in build-fuzz and runs them).
# Each fuzz/NAME_fuzz.cpp becomes fuzz_NAME, linked with -fsanitize=fuzzer against the part it
# exercises; the whole build is compiled with -fsanitize=fuzzer-no-link (coverage) and the
# sanitizers of FSSIM_SANITIZE.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "FSSIM_BUILD_FUZZ needs clang (libFuzzer): configure with "
                      "-DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14 "
                      "(Debian packages clang-14, libfuzzer-14-dev)")
endif()
set(fuzz_parts testbed fssim_model state_csv fssim_render captures fssim_calibrate
    telemetry fssim_devices scenario fssim_sections)
while(fuzz_parts)
  list(POP_FRONT fuzz_parts name part)
  add_executable(fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}_fuzz.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${part})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/sim)
  # The scenario harness finds the shipped testbeds in the source tree (FSSIM_DATA_DIR).
  target_compile_definitions(fuzz_${name} PRIVATE FSSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endwhile()
