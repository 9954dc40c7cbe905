# Tests of `drivecal report` (docs/run-report.md): a run log with known signals is plotted; the
# PNGs are read back with OpenCV (imgcodecs) and checked for the colours of the series and the
# event markers; index.md for the events and blocks.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
drivecal_test(runreport_test
  SOURCES run_report_test.cpp run_series_test.cpp
  DEPS drivecal::runreport drivecal::runlog drivecal::report ${OpenCV_LIBS})
# White-box test of the private data preparation (run_series_test.cpp).
target_include_directories(runreport_test PRIVATE ${OpenCV_INCLUDE_DIRS}
                                                  ${CMAKE_CURRENT_SOURCE_DIR}/../../lib/runreport/src)
