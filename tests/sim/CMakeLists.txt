drivecal_test(sim_test
  SOURCES
    machine_definition_test.cpp
    disturbance_frf_test.cpp
    drive_truth_test.cpp
    feed_drive_test.cpp
    impulse_hammer_test.cpp
    spindle_test.cpp
    machine_test.cpp
    cutting_job_test.cpp
    cutting_process_test.cpp
    allocation_guard.cpp
  DEPS drivecal::sim drivecal::workpiece)
