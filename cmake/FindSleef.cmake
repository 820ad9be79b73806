# FindSleef: the SLEEF vectorised math library (Debian 12's libsleef-dev 3.5 installs no CMake
# package, only sleef.pc). Defines Sleef::sleef and Sleef_VERSION.
find_path(Sleef_INCLUDE_DIR sleef.h)
find_library(Sleef_LIBRARY sleef)

if(Sleef_INCLUDE_DIR AND EXISTS "${Sleef_INCLUDE_DIR}/sleef.h")
  file(STRINGS "${Sleef_INCLUDE_DIR}/sleef.h" _sleef_version_lines
       REGEX "#define SLEEF_VERSION_(MAJOR|MINOR|PATCHLEVEL)")
  string(REGEX REPLACE ".*MAJOR[ \t]+([0-9]+).*" "\\1" _maj "${_sleef_version_lines}")
  string(REGEX REPLACE ".*MINOR[ \t]+([0-9]+).*" "\\1" _min "${_sleef_version_lines}")
  string(REGEX REPLACE ".*PATCHLEVEL[ \t]+([0-9]+).*" "\\1" _pat "${_sleef_version_lines}")
  set(Sleef_VERSION "${_maj}.${_min}.${_pat}")
endif()

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Sleef
  REQUIRED_VARS Sleef_LIBRARY Sleef_INCLUDE_DIR
  VERSION_VAR Sleef_VERSION)

if(Sleef_FOUND AND NOT TARGET Sleef::sleef)
  add_library(Sleef::sleef UNKNOWN IMPORTED)
  set_target_properties(Sleef::sleef PROPERTIES
    IMPORTED_LOCATION "${Sleef_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${Sleef_INCLUDE_DIR}")
endif()
mark_as_advanced(Sleef_INCLUDE_DIR Sleef_LIBRARY)
