# fssim_require(PACKAGE TARGET DEBIAN_PACKAGE): find_package that stops configuration with the
# name of the Debian package to install when PACKAGE (or its imported TARGET) is missing.
macro(fssim_require pkg target debpkg)
  find_package(${pkg} QUIET)
  if(NOT ${pkg}_FOUND OR NOT TARGET ${target})
    message(FATAL_ERROR "Missing dependency ${pkg}: install the Debian package '${debpkg}' "
                        "(as root: apt-get install -y ${debpkg}; scripts/install-deps.sh "
                        "installs everything fssim needs)")
  endif()
endmacro()
