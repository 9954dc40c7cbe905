# One target per module; dependencies point one way (docs/architecture.md).
set(DRIVECAL_MODULES core physics lsv2 lsv2client nc sim tncserver hdf5 capture acquire
    frf modal identify compensator profile report refit
    provenance cutting workpiece process machining estimation
    detect chatter afc runlog monitor runreport wizard)
# DRIVECAL_SKIP_MODULES (a list) leaves modules out, with their tests and fuzz targets, e.g. to
# build the rest while one is being reworked.
foreach(module IN LISTS DRIVECAL_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt AND
     NOT module IN_LIST DRIVECAL_SKIP_MODULES)
    add_subdirectory(${module})
  endif()
endforeach()
