# PNG plots of `drivecal refit --report DIR` (docs/report.md): a small figure layer over PLplot
# (pkg-config plplot, device pngcairo from plplot-driver-cairo) and the domain plots of one axis.
# PLplot stays private: no PLplot type in a public header.
find_package(PkgConfig REQUIRED)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)

drivecal_module(report
  SOURCES
    src/axis_report.cpp
    src/figure.cpp
    src/plot_support.cpp
    src/report_index.cpp
  PUBLIC_DEPS drivecal::core drivecal::identify drivecal::frf drivecal::modal drivecal::compensator
  PRIVATE_DEPS PkgConfig::PLPLOT)
