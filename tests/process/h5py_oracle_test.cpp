// h5py (an independent HDF5 binding) opens a written process file and finds the documented
// attributes, dtypes, shapes, units and values (check_process.py).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "drivecal/process/process_writer.hpp"
#include "test_support.hpp"

namespace drivecal::process {
namespace {

using testing::TempDir;

nlohmann::json vector3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json expectation(const std::filesystem::path& path, const ProcessData& data) {
  const ProcessHeader& h = data.header;
  const std::size_t n = data.states.size();
  nlohmann::json e;
  e["path"] = path.string();
  e["attrs"]["/"] = {{"format", "drivecal-process"},
                     {"format_version", 1},
                     {"creator", h.creator},
                     {"creator_version", h.creator_version},
                     {"created_utc", h.created_utc}};
  e["attrs"]["/tool"] = {{"id", h.tool.id},
                         {"shape", h.tool.shape},
                         {"diameter_m", h.tool.diameter_m},
                         {"corner_radius_m", h.tool.corner_radius_m},
                         {"flutes", h.tool.flutes},
                         {"helix_angle_rad", h.tool.helix_angle_rad},
                         {"json", h.tool.json}};
  e["attrs"]["/material"] = {{"name", h.material.name},
                             {"Ktc_N_per_m2", h.material.Ktc_N_per_m2},
                             {"Kae_N_per_m", h.material.Kae_N_per_m}};
  e["attrs"]["/simulation"] = {{"raster_resolution_m", h.raster_resolution_m},
                               {"state_period_s", h.state_period_s},
                               {"spindle_direction", h.spindle_direction},
                               {"samples_per_tooth", h.samples_per_tooth}};
  e["attrs"]["/blocks/motion"] = {
      {"codes",
       "0 none, 1 rapid (G0), 2 linear (G1), 3 arc_cw (G2), 4 arc_ccw (G3), 5 dwell (G4)"}};
  e["vector_attrs"]["/stock"] = {{"min_m", vector3(h.stock.min_m)},
                                 {"max_m", vector3(h.stock.max_m)}};
  e["program"] = {{"text", h.program_text}, {"name", h.program_name}};
  const std::size_t row = 812;
  auto& d = e["datasets"];
  d["/states/t_nominal_s"] = {
      {"unit", "s"},     {"dtype", "float64"}, {"shape", {n}},
      {"chunked", true}, {"compressed", true}, {"values", {{"812", data.states.t_nominal_s[row]}}}};
  d["/states/mean_force_N"] = {{"unit", "N"},
                               {"dtype", "float64"},
                               {"shape", {n, 3}},
                               {"compressed", true},
                               {"values", {{"812", vector3(data.states.mean_force_N[row])}}}};
  d["/states/position_m"] = {{"unit", "m"},
                             {"values", {{"812", vector3(data.states.position_m[row])}}}};
  nlohmann::json teeth = nlohmann::json::array();
  for (int j = 0; j < data.states.flutes; ++j) {
    teeth.push_back(data.states.tooth_mean_torque_Nm_at(row, j));
  }
  d["/states/tooth_mean_torque_Nm"] = {
      {"unit", "N*m"}, {"shape", {n, 3}}, {"values", {{"812", teeth}}}};
  d["/states/mean_torque_Nm"] = {{"unit", "N*m"},
                                 {"values", {{"812", data.states.mean_torque_Nm[row]}}}};
  d["/states/spindle_speed_rad_per_s"] = {{"unit", "rad/s"}};
  d["/states/mrr_m3_per_s"] = {{"unit", "m^3/s"}};
  d["/states/torque_gain_Nm_per_m"] = {{"unit", "N*m/m"}};
  d["/states/engaged"] = {
      {"unit", "1"}, {"dtype", "uint8"}, {"values", {{"812", data.states.engaged[row]}, {"7", 0}}}};
  d["/states/block_index"] = {{"dtype", "int64"}, {"values", {{"812", 2}}}};
  d["/states/block_number"] = {{"dtype", "int64"}, {"values", {{"812", 30}}}};
  d["/blocks/motion"] = {{"dtype", "int8"}, {"shape", {8}}, {"values", {{"1", 1}, {"5", 5}}}};
  d["/blocks/start_m"] = {
      {"unit", "m"}, {"shape", {8, 3}}, {"values", {{"3", vector3(data.blocks[3].start_m)}}}};
  d["/blocks/feed_m_per_s"] = {{"unit", "m/s"}, {"values", {{"4", data.blocks[4].feed_m_per_s}}}};
  return e;
}

std::filesystem::path write_file(const TempDir& dir, const ProcessData& data) {
  const auto path = dir.file("p.h5");
  WriterOptions options;
  options.chunk_rows = 500;
  options.sync_to_disk = false;
  write_process(path, data, options);
  return path;
}

TEST(ProcessH5pyOracle, SeesTheDocumentedLayoutUnitsAndValues) {
  TempDir dir;
  const ProcessData data = testing::synthetic_process();
  const auto path = write_file(dir, data);
  const auto expect_path = dir.file("expect.json");
  std::ofstream(expect_path) << expectation(path, data).dump(2);
  std::string output;
  EXPECT_EQ(testing::run_python_check(expect_path, output), 0) << output;
  EXPECT_THAT(output, ::testing::HasSubstr("OK"));
}

TEST(ProcessH5pyOracle, CatchesADeliberatelyWrongExpectation) {
  // The oracle itself must be able to fail: a wrong unit, a wrong value, a wrong shape.
  TempDir dir;
  const ProcessData data = testing::synthetic_process();
  const auto path = write_file(dir, data);
  nlohmann::json e = expectation(path, data);
  e["datasets"]["/states/mean_force_N"]["unit"] = "kN";
  e["datasets"]["/states/mean_torque_Nm"]["values"]["812"] = 1.5;
  e["datasets"]["/blocks/start_m"]["shape"] = {8, 2};
  const auto expect_path = dir.file("expect.json");
  std::ofstream(expect_path) << e.dump(2);
  std::string output;
  EXPECT_EQ(testing::run_python_check(expect_path, output), 1) << output;
  EXPECT_THAT(output, ::testing::HasSubstr("/states/mean_force_N: unit 'N', expected 'kN'"));
  EXPECT_THAT(output, ::testing::HasSubstr("/states/mean_torque_Nm[812]"));
  EXPECT_THAT(output, ::testing::HasSubstr("/blocks/start_m: shape (8, 3)"));
}

}  // namespace
}  // namespace drivecal::process
