#!/usr/bin/env bash
# Installs every Debian 12 package fssim needs to build, test, render and benchmark.
# Used by the README's set-up commands and by .ci/run. Run as root.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
packages=(
  build-essential cmake pkg-config git
  libmujoco-dev libmujoco-samples   # physics engine (+ mujoco-simulate/-testspeed/-record samples)
  libqhull-dev                      # named by the MuJoCo CMake package's include path
  libeigen3-dev                     # linear algebra for the analytic model
  libyaml-cpp-dev                   # testbed and scenario files
  libosmesa6-dev                    # offscreen OpenGL for renders without a display
  libgtest-dev libgmock-dev         # unit tests
  libbenchmark-dev                  # speed comparisons against MuJoCo
  libcli11-dev                      # command-line parsing
  libfmt-dev                        # formatting (shortest round-trip doubles)
  nlohmann-json3-dev                # JSON outputs
  libceres-dev                      # least squares for calibration
  libpng-dev                        # PNG stills
  ffmpeg                            # H.264 MP4 videos, ffprobe in tests
  gnuplot-nox                       # comparison plots, sweep figures
  slurm-wlm munge                   # the slurm engine of `fssim sweep` and its tests
                                    # (scripts/slurm-up.sh starts a one-node cluster)
  liburdfdom-tools                  # check_urdf: the tests validate the URDF export with it
  python3-dev                       # Python headers for the `import fssim` extension module
  pybind11-dev python3-pybind11     # the extension's C++/Python bindings (CMake package)
  python3-numpy                     # arrays the module returns
  python3-pytest                    # the Python tests (run by ctest)
  python3-matplotlib                # examples/python/ plots (PNG, Agg backend), PNG reads in tests
  libjs-three                       # three.js + OrbitControls, inlined into `fssim view` pages
  libjs-dygraphs                    # the plots of `fssim view` pages
  libcpp-httplib-dev                # `fssim view --serve`; the browser tests' WebDriver client
  libpcap-dev tcpdump               # `fssim log import` reads packet captures; the lab tests make them
  chromium chromium-driver          # browser tests of the viewer (headless, software renderer)
  clang-14 libfuzzer-14-dev         # libFuzzer harnesses (scripts/fuzz.sh): libFuzzer needs clang
)
if [[ $(id -u) -ne 0 ]]; then SUDO=sudo; else SUDO=; fi
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends "${packages[@]}"
