# Installed as component workbench, the Debian package drivecal (cmake/Packaging.cmake).
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME workbench)
drivecal_app(drivecal SOURCES main.cpp
  DEPS drivecal::acquire drivecal::refit drivecal::machining drivecal::runreport drivecal::wizard
       CLI11::CLI11)
