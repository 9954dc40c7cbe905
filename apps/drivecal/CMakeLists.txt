drivecal_app(drivecal SOURCES main.cpp DEPS drivecal::acquire drivecal::refit drivecal::machining CLI11::CLI11)
