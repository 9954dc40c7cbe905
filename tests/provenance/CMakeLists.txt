drivecal_test(provenance_test SOURCES provenance_test.cpp DEPS drivecal::provenance)
