# drivecal::sim and drivecal::acquire are linked by the tests only: the virtual-tnc-like capture
# (sim_sweep_capture.hpp). synthetic_plant.hpp is an independent plant written for these tests.
drivecal_test(identify_test
  SOURCES
    savitzky_golay_test.cpp
    level_crossing_test.cpp
    segmentation_test.cpp
    static_friction_fit_test.cpp
    presliding_fit_test.cpp
    synthetic_plant_test.cpp
    sim_sweep_test.cpp
    synthetic_plant.cpp
    sim_sweep_capture.cpp
  DEPS drivecal::identify drivecal::sim drivecal::acquire)
