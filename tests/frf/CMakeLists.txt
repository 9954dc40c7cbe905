# Tests of the FRF module: synthetic impulse records of a known two-mode system (synthetic.cpp),
# UFF58 round trips, a golden file (data/golden_frf.uff) and a pyuff-style oracle (uff_oracle.py,
# /usr/bin/python3 with numpy), external DAQ alignment.
drivecal_test(frf_test
  SOURCES
    daq_alignment_test.cpp
    frf_estimator_test.cpp
    motion_rule_test.cpp
    hit_finder_test.cpp
    synthetic.cpp
    uff58_test.cpp
  DEPS drivecal::frf Eigen3::Eigen)
