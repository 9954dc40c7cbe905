# Tests of the report plots (docs/report.md): PNGs are read back with OpenCV (imgcodecs) and
# checked for size, content and the colours of known series.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
drivecal_test(report_test
  SOURCES
    report_test_support.cpp
    figure_test.cpp
    plot_support_test.cpp
    axis_report_test.cpp
    report_index_test.cpp
  DEPS drivecal::report ${OpenCV_LIBS})
target_include_directories(report_test PRIVATE ${OpenCV_INCLUDE_DIRS})
# White-box test of the private data preparation (plot_support_test.cpp).
target_include_directories(report_test PRIVATE ${PROJECT_SOURCE_DIR}/lib/report/src)
