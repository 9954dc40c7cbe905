drivecal_test(profile_test
  SOURCES profile_test.cpp profile_io_test.cpp spindle_section_test.cpp
  DEPS drivecal::profile)
