# Tools, work materials and the mechanistic milling force model (docs/cutting-model.md).
# No OpenCV, Ceres or NLopt: the runtime links this module.
drivecal_module(cutting
  SOURCES
    src/tool.cpp
    src/material.cpp
    src/milling_force.cpp
  PUBLIC_DEPS drivecal::core Eigen3::Eigen nlohmann_json::nlohmann_json)
