configure_file(include/drivecal/core/version.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/include/drivecal/core/version.hpp @ONLY)
drivecal_module(core
  SOURCES src/error.cpp src/json_fields.cpp src/number_text.cpp
  PUBLIC_DEPS nlohmann_json::nlohmann_json)
target_include_directories(drivecal_core PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/include)
