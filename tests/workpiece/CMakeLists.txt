drivecal_test(workpiece_test
  SOURCES height_field_test.cpp sweep_volume_test.cpp engagement_test.cpp
          finished_wall_test.cpp
  DEPS drivecal::workpiece)
