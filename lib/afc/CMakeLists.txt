# Adaptive feed control (docs/afc.md) and the per-tool limits table (docs/afc-limits.md). A
# runtime module: core and nlohmann_json only.
drivecal_module(afc
  SOURCES src/limits.cpp src/limits_io.cpp src/feed_controller.cpp
  PUBLIC_DEPS drivecal::core nlohmann_json::nlohmann_json)
