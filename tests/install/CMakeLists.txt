# Installation and packaging (docs/install.md, cmake/Packaging.cmake): --help/--version of every
# executable, the man pages against the --help texts, `cmake --install` and the installed tree
# at work, and the Debian packages built by CPack. Python 3 scripts; label `install`.
if(NOT (TARGET drivecal AND TARGET drivecal-monitor AND TARGET virtual-tnc))
  return()
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)

set(version_header ${PROJECT_BINARY_DIR}/lib/core/include/drivecal/core/version.hpp)
set(executables drivecal=$<TARGET_FILE:drivecal> drivecal-monitor=$<TARGET_FILE:drivecal-monitor>
                virtual-tnc=$<TARGET_FILE:virtual-tnc>)
set(here ${CMAKE_CURRENT_SOURCE_DIR})

add_test(NAME InstallEveryExecutableAnswersHelpAndVersion
         COMMAND Python3::Interpreter ${here}/check_cli.py ${version_header} ${executables})
add_test(NAME InstallManPagesDocumentEveryOptionOfTheHelp
         COMMAND Python3::Interpreter ${here}/check_man_pages.py ${version_header}
                 ${PROJECT_SOURCE_DIR}/docs/man ${executables})
add_test(NAME InstallTreeRunsWithItsOwnData
         COMMAND Python3::Interpreter ${here}/check_install.py ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR} ${version_header})
set_tests_properties(InstallEveryExecutableAnswersHelpAndVersion
                     InstallManPagesDocumentEveryOptionOfTheHelp
                     PROPERTIES LABELS install TIMEOUT 120 ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)
set_tests_properties(InstallTreeRunsWithItsOwnData PROPERTIES
  LABELS install TIMEOUT 600 ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)

# The packages: the fixture builds what they hold (a no-op after a full build) and runs CPack
# into packages/; the check reads the .deb files with dpkg-deb and apt.
find_program(DRIVECAL_DPKG_DEB dpkg-deb)
find_program(DRIVECAL_DPKG_SHLIBDEPS dpkg-shlibdeps)
if(DRIVECAL_DPKG_DEB AND DRIVECAL_DPKG_SHLIBDEPS)
  set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/packages)
  add_test(NAME InstallPackagesBuild
           COMMAND Python3::Interpreter ${here}/check_packages.py build ${PROJECT_BINARY_DIR}
                   ${package_dir})
  set_tests_properties(InstallPackagesBuild PROPERTIES
    FIXTURES_SETUP drivecal_packages LABELS install TIMEOUT 1800 RUN_SERIAL TRUE
    ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)
  add_test(NAME InstallPackagesHoldTheirFilesAndDebianDepends
           COMMAND Python3::Interpreter ${here}/check_packages.py check ${package_dir}
                   ${PROJECT_SOURCE_DIR} ${version_header})
  set_tests_properties(InstallPackagesHoldTheirFilesAndDebianDepends PROPERTIES
    FIXTURES_REQUIRED drivecal_packages LABELS install TIMEOUT 300
    ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)
else()
  message(STATUS "dpkg-deb or dpkg-shlibdeps (dpkg-dev) missing: the package tests are left out")
endif()
