drivecal_app(drivecal SOURCES main.cpp DEPS drivecal::acquire drivecal::refit CLI11::CLI11)
