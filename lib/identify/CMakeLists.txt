# Inertia and LuGre friction from sweep runs (docs/friction-identification.md).
find_package(Ceres REQUIRED)
find_package(NLopt REQUIRED)
drivecal_module(identify
  SOURCES
    src/covariance_support.cpp
    src/inertia_fit.cpp
    src/level_crossing.cpp
    src/presliding_fit.cpp
    src/savitzky_golay.cpp
    src/segmentation.cpp
    src/static_friction_fit.cpp
    src/statistics.cpp
    src/sweep_identification.cpp
    src/sweep_signals.cpp
  PUBLIC_DEPS drivecal::core drivecal::physics drivecal::capture Eigen3::Eigen
  PRIVATE_DEPS Ceres::ceres NLopt::nlopt)
