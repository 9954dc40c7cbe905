# drivecal::sim is linked here only, for its analytic disturbance FRF as a realistic test case.
drivecal_test(modal_test
  SOURCES
    frf_test_support.cpp
    modal_model_test.cpp
    weighted_frf_test.cpp
    lscf_test.cpp
    stabilisation_diagram_test.cpp
    pole_cluster_test.cpp
    residue_fit_test.cpp
    term_model_test.cpp
    modal_refinement_test.cpp
    modal_fit_test.cpp
    modal_fit_overrides_test.cpp
    channel_delay_test.cpp
  DEPS drivecal::modal drivecal::sim)
# White-box test of the private analytic derivatives (term_model_test.cpp).
target_include_directories(modal_test PRIVATE ${PROJECT_SOURCE_DIR}/lib/modal/src)
