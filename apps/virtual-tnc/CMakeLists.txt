# virtual-tnc: the simulated iTNC 530 serving LSV-2 (docs/virtual-tnc.md).
# Installed as component simulator, the Debian package drivecal-virtual-tnc (cmake/Packaging.cmake).
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME simulator)
drivecal_app(virtual-tnc SOURCES main.cpp DEPS drivecal::tncserver CLI11::CLI11)
