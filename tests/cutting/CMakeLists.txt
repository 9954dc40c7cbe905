drivecal_test(cutting_test
  SOURCES tool_test.cpp material_test.cpp milling_force_test.cpp
  DEPS drivecal::cutting drivecal_allocation_counter)
