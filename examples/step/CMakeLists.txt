# A program built against an installed fssim: find_package(fssim) and link fssim::fssim.
#   cmake --install build --prefix /tmp/fssim
#   cmake -S examples/step -B /tmp/step -DCMAKE_PREFIX_PATH=/tmp/fssim && cmake --build /tmp/step
#   /tmp/step/fssim_step_example /tmp/fssim/share/fssim/scenarios/default.yaml
cmake_minimum_required(VERSION 3.22)
project(fssim_step_example LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(fssim REQUIRED)
add_executable(fssim_step_example main.cpp)
target_link_libraries(fssim_step_example PRIVATE fssim::fssim)
