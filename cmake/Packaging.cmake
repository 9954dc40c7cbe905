# Installation and Debian packages (docs/install.md). Included once from the root CMakeLists.txt
# after the apps, whose install(TARGETS) rules name their component with
# CMAKE_INSTALL_DEFAULT_COMPONENT_NAME (apps/*/CMakeLists.txt).
#
# Components, one .deb each (CPACK_DEB_COMPONENT_INSTALL):
#   monitor   -> drivecal-monitor      the runtime: drivecal-monitor, its man page, the example
#                                      limits file; never Ceres, NLopt, OpenCV or PLplot
#   simulator -> drivecal-virtual-tnc  the simulated control: virtual-tnc and its man page
#   workbench -> drivecal              the workbench: drivecal, its man page, the material and
#                                      tool tables and the example part programs; depends on
#                                      drivecal-virtual-tnc (local control without --host)
# The Depends lines come from dpkg-shlibdeps on the installed executables, so they name exactly
# the Debian 12 runtime libraries each executable links (tests/install/check_packages.py); only
# plug-ins loaded at run time are listed by hand.
include(GNUInstallDirs)

set(DRIVECAL_DATA_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/drivecal/datasets)

# Shipped data. lib/machining's find_data_file() looks for it at
# <executable dir>/../share/drivecal/datasets, so an installed tree is relocatable.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/datasets/limits
        DESTINATION ${DRIVECAL_DATA_INSTALL_DIR} COMPONENT monitor)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/datasets/materials ${PROJECT_SOURCE_DIR}/datasets/tools
                  ${PROJECT_SOURCE_DIR}/datasets/parts
        DESTINATION ${DRIVECAL_DATA_INSTALL_DIR} COMPONENT workbench)

# Man pages (docs/man/*.1), compressed as Debian ships them (gzip -n: no name or time stamp, so
# the packages are reproducible).
find_program(DRIVECAL_GZIP gzip REQUIRED)
set(_man_pages drivecal:workbench drivecal-monitor:monitor virtual-tnc:simulator)
set(_man_outputs)
foreach(_man_entry IN LISTS _man_pages)
  string(REPLACE ":" ";" _man_entry ${_man_entry})
  list(GET _man_entry 0 _man_page)
  list(GET _man_entry 1 _man_component)
  set(_man_source ${PROJECT_SOURCE_DIR}/docs/man/${_man_page}.1)
  set(_man_output ${PROJECT_BINARY_DIR}/man/${_man_page}.1.gz)
  add_custom_command(OUTPUT ${_man_output}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/man
    COMMAND ${DRIVECAL_GZIP} -n -9 -c ${_man_source} > ${_man_output}
    DEPENDS ${_man_source}
    COMMENT "Compressing man page ${_man_page}.1"
    VERBATIM)
  list(APPEND _man_outputs ${_man_output})
  install(FILES ${_man_output} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1
          COMPONENT ${_man_component})
endforeach()
add_custom_target(drivecal_man_pages ALL DEPENDS ${_man_outputs})

# CPack: Debian packages, one per component.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME drivecal)
set(CPACK_PACKAGE_VENDOR "drivecal")
set(CPACK_PACKAGE_CONTACT "drivecal maintainers <drivecal@localhost>")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
# CPack's own default summary, so that CPackDeb takes the first line of each component's
# description as that package's summary instead of prepending one summary to all three.
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${CMAKE_PROJECT_NAME} built using CMake")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_COMPONENTS_ALL monitor simulator workbench)
set(CPACK_SOURCE_GENERATOR TGZ)
set(CPACK_SOURCE_IGNORE_FILES "/\\.git/" "/build/" "/out/" "__pycache__")
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "https://example.invalid/drivecal")
set(CPACK_DEBIAN_ENABLE_COMPONENT_DEPENDS ON)

set(CPACK_COMPONENT_MONITOR_DISPLAY_NAME "drivecal-monitor")
set(CPACK_DEBIAN_MONITOR_PACKAGE_NAME drivecal-monitor)
set(CPACK_COMPONENT_MONITOR_DESCRIPTION
    "sensorless force monitoring and adaptive feed control for CNC machining centres
drivecal-monitor follows a machining centre over the control's LSV-2 link and estimates the
tool-tip forces and the spindle torque from the feed-drive signals with the machine profile
that the drivecal workbench identified. It detects tool breakage, tip loss, wear and chatter
and adapts the feed override along the virtual process. Without --host it runs against a local
virtual-tnc (package drivecal-virtual-tnc).")
set(CPACK_DEBIAN_MONITOR_PACKAGE_SUGGESTS "drivecal-virtual-tnc (= ${PROJECT_VERSION}), drivecal")

set(CPACK_COMPONENT_SIMULATOR_DISPLAY_NAME "virtual-tnc")
set(CPACK_DEBIAN_SIMULATOR_PACKAGE_NAME drivecal-virtual-tnc)
set(CPACK_COMPONENT_SIMULATOR_DESCRIPTION
    "simulated 3-axis machining centre with a Heidenhain-style LSV-2 control
virtual-tnc simulates a machining centre's ball-screw feed drives, spindle, impulse hammer and
cutting process and serves the LSV-2 protocol of an iTNC 530 on loopback, so drivecal and
drivecal-monitor can be commissioned and tried without a machine.")

set(CPACK_COMPONENT_WORKBENCH_DISPLAY_NAME "drivecal")
set(CPACK_DEBIAN_WORKBENCH_PACKAGE_NAME drivecal)
set(CPACK_COMPONENT_WORKBENCH_DEPENDS simulator)
set(CPACK_COMPONENT_WORKBENCH_DESCRIPTION
    "feed-drive identification and virtual machining workbench for CNC machining centres
drivecal records constant-velocity sweeps and impulse-hammer tests over the control's LSV-2
link, identifies inertia, LuGre friction, the disturbance FRF, a modal model and a Kalman
compensator per axis, writes the machine profile, simulates part programs into process files
and plots the runs of drivecal-monitor. Ships the material and tool tables and example part
programs.")
# PLplot loads its PNG driver as a plug-in, which dpkg-shlibdeps cannot see.
set(CPACK_DEBIAN_WORKBENCH_PACKAGE_DEPENDS "plplot-driver-cairo (>= 5.15.0)")
set(CPACK_DEBIAN_WORKBENCH_PACKAGE_SUGGESTS "drivecal-monitor (= ${PROJECT_VERSION})")

include(CPack)
