drivecal_app(drivecal SOURCES main.cpp
  DEPS drivecal::acquire drivecal::refit drivecal::machining drivecal::runreport CLI11::CLI11)
