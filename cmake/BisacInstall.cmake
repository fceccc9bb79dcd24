# `cmake --install build --prefix P` (issue 14): headers, static libraries, the
# `bisac` binary and a relocatable CMake package, so that a user's project does
# find_package(bisac) and links bisac::core, bisac::montecarlo or bisac::cli
# (the command line as a library: a user's `bisac` with a planner of its own).
#
#   P/include/bisac/core/*.h, P/include/bisac/montecarlo/*.h, .../montecarlo/cli/*.h
#   P/lib/libbisac_core.a, P/lib/libbisac_montecarlo.a, P/lib/libbisac_cli.a
#   P/bin/bisac
#   P/lib/cmake/bisac/bisacConfig.cmake, bisacConfigVersion.cmake, bisacTargets*.cmake
#
# Include layout: the headers keep the tree's layout under include/bisac/, and
# the exported targets put both P/include and P/include/bisac on the include
# path. Users write the namespaced #include <bisac/core/crb.h>; the headers'
# own #include "core/geometry.h" (as in the tree) resolve through
# P/include/bisac, so no header is rewritten at install and the installed
# files are byte-for-byte the tree's.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(BISAC_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/bisac
    CACHE STRING "Where bisacConfig.cmake is installed (relative to the prefix)")

# Export names: bisac::core, bisac::montecarlo, bisac::cli, bisac::bisac; the helpers
# bisac::options (C++20; the warning flags stay in the build) and
# bisac::random123 (its include path is found again by bisacConfig.cmake).
set_target_properties(bisac_core PROPERTIES EXPORT_NAME core)
set_target_properties(bisac_montecarlo PROPERTIES EXPORT_NAME montecarlo)
set_target_properties(bisac_cli PROPERTIES EXPORT_NAME cli)
set_target_properties(bisac_options PROPERTIES EXPORT_NAME options)
set_target_properties(bisac_random123 PROPERTIES EXPORT_NAME random123)
set_target_properties(bisac PROPERTIES EXPORT_NAME bisac)

install(TARGETS bisac_core bisac_montecarlo bisac_cli
        EXPORT bisacTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} ${CMAKE_INSTALL_INCLUDEDIR}/bisac)
install(TARGETS bisac_options bisac_random123 bisac
        EXPORT bisacTargets
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Every header of the three libraries (montecarlo/ holds cli/; by pattern, so
# headers added later are installed too).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/core/
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/bisac/core
        FILES_MATCHING PATTERN "*.h")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/montecarlo/
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/bisac/montecarlo
        FILES_MATCHING PATTERN "*.h" PATTERN "campaigns" EXCLUDE)

install(EXPORT bisacTargets
        NAMESPACE bisac::
        DESTINATION ${BISAC_INSTALL_CMAKEDIR})
configure_package_config_file(
  ${PROJECT_SOURCE_DIR}/cmake/bisacConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cmake/bisacConfig.cmake
  INSTALL_DESTINATION ${BISAC_INSTALL_CMAKEDIR})
# 0.x: a minor version may break the API, so only the same minor matches.
write_basic_package_version_file(
  ${PROJECT_BINARY_DIR}/cmake/bisacConfigVersion.cmake
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMinorVersion)
# Build identity (cmake/BisacBuildId.cmake): bisac_add_build_id for the programs built on the
# package, and the installed libraries' id that their ids include.
install(FILES ${PROJECT_SOURCE_DIR}/cmake/BisacBuildId.cmake ${PROJECT_SOURCE_DIR}/cmake/bisac_build_id.cmake
              ${BISAC_LIBRARIES_BUILD_ID_FILE}
        DESTINATION ${BISAC_INSTALL_CMAKEDIR})
install(FILES ${PROJECT_BINARY_DIR}/cmake/bisacConfig.cmake
              ${PROJECT_BINARY_DIR}/cmake/bisacConfigVersion.cmake
        DESTINATION ${BISAC_INSTALL_CMAKEDIR})
