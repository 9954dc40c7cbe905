# The Kalman compensator (docs/compensator.md): realisation of the fitted disturbance FRF, exact
# discretisation, DARE by structure-preserving doubling, current-estimator export as a discrete
# LTI system, bandwidth and noise metrics, NLopt tuning of the process noise.
if(NOT TARGET drivecal::modal)
  message(STATUS "compensator: drivecal::modal not there yet, skipping the module")
  return()
endif()
find_package(NLopt REQUIRED)
drivecal_module(compensator
  SOURCES
    src/state_space.cpp
    src/frequency_response.cpp
    src/modal_realisation.cpp
    src/balanced_reduction.cpp
    src/dare.cpp
    src/kalman_design.cpp
    src/bandwidth.cpp
    src/noise_gain.cpp
    src/output_filter.cpp
    src/measured_validation.cpp
    src/compensator_design.cpp
    src/profile_terms.cpp
  PUBLIC_DEPS drivecal::core drivecal::modal drivecal::profile Eigen3::Eigen
  PRIVATE_DEPS NLopt::nlopt)
