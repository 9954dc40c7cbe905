drivecal_test(nc_test SOURCES program_test.cpp interpolator_test.cpp
  DEPS drivecal::nc drivecal_allocation_counter)
