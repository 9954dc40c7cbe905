drivecal_module(sim
  SOURCES
    src/machine_definition.cpp
    src/axis_model.cpp
    src/feed_drive.cpp
    src/disturbance_frf.cpp
    src/drive_truth.cpp
    src/impulse_hammer.cpp
    src/spindle.cpp
    src/cutting_job.cpp
    src/cutting_process.cpp
    src/machine.cpp
  PUBLIC_DEPS drivecal::physics drivecal::nc drivecal::cutting drivecal::core Eigen3::Eigen
              nlohmann_json::nlohmann_json
  # The z-map (OpenCV) stays behind CuttingProcess's pimpl: sim's headers do not include it.
  PRIVATE_DEPS drivecal::workpiece)
# drive_truth.hpp compares with a profile (lib/profile: core, physics, JSON only).
target_link_libraries(drivecal_sim PUBLIC drivecal::profile)
