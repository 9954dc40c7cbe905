# drivecal::afc (docs/afc.md): the feed controller on a plant model and the limits reader.
drivecal_test(afc_test
  SOURCES afc_plant.cpp feed_controller_test.cpp limits_test.cpp
  DEPS drivecal::afc drivecal_allocation_counter)

# Stability of the scenario part programs against virtual-tnc's tool-tip mode (lib/sim: a test
# dependency only; lib/afc itself does not link it).
drivecal_test(afc_parts_test
  SOURCES parts_stability_test.cpp
  DEPS drivecal::sim nlohmann_json::nlohmann_json)
