drivecal_test(core_test SOURCES json_fields_test.cpp number_text_test.cpp DEPS drivecal::core)
