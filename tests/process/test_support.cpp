#include "test_support.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>

namespace drivecal::process::testing {

const char* const kProgramText =
    "%PART G71 *\n"
    "N10 S6000 M3\n"
    "N20 G0 X10 Y0 Z-2\n"
    "N30 G1 X60 F600\n"
    "N40 X60.02\n"
    "N30 X80 F480\n"
    "N50 G4 P0.1\n"
    "N60 X85 F600\n"
    "N70 M30\n";
const char* const kProgramSha256 =
    "a54d09360ee2974aad63da61081c5198316fe007a59cf06a0a0bcb6268dfa910";

TempDir::TempDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info != nullptr ? std::string(info->test_suite_name()) + "." + info->name()
                                     : std::string("process");
  for (char& c : name) {
    if (c == '/') c = '_';
  }
  path_ = std::filesystem::path(DRIVECAL_BINARY_DIR) / "tests" / "process" / "tmp" /
          (name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  if (std::getenv("DRIVECAL_KEEP_TEST_FILES") != nullptr) return;  // for debugging
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

ProcessHeader synthetic_header(int flutes) {
  ProcessHeader h;
  h.creator = "process_test";
  h.creator_version = "0.1.0-test";
  h.created_utc = "2026-12-13T07:30:00Z";
  h.program_name = "PART.nc";
  h.program_text = kProgramText;
  h.program_sha256 = kProgramSha256;
  h.tool.id = 7;
  h.tool.name = "D12 Z3 bull nose";
  h.tool.shape = "bull-nose";
  h.tool.diameter_m = 0.012;
  h.tool.corner_radius_m = 0.0005;
  h.tool.flutes = flutes;
  h.tool.helix_angle_rad = 0.5235987755982988;
  h.tool.flute_length_m = 0.026;
  h.tool.runout_m = 5e-6;
  h.tool.runout_angle_rad = 0.25;
  h.tool.json = R"({"id": 7, "diameter_mm": 12.0})";
  h.material.name = "Al7075-T6";
  h.material.Ktc_N_per_m2 = 796e6;
  h.material.Krc_N_per_m2 = 168e6;
  h.material.Kac_N_per_m2 = 222e6;
  h.material.Kte_N_per_m = 27.7e3;
  h.material.Kre_N_per_m = 30.8e3;
  h.material.Kae_N_per_m = 1.8e3;
  h.material.source = "Altintas, Manufacturing Automation, 2nd ed., Table 2.1";
  h.stock.min_m = {-0.01, -0.02, -0.03};
  h.stock.max_m = {0.1, 0.02, 0.0};
  h.raster_resolution_m = 2.5e-4;
  h.state_period_s = 0.005;
  h.spindle_direction = 1;
  h.samples_per_tooth = 24;
  h.options_json = R"({"max_acceleration_mm_per_s2": 2500.0})";
  return h;
}

double state_value(std::size_t row, int slot) {
  return 0.25 * static_cast<double>(row) + 1000.0 * static_cast<double>(slot);
}

namespace {

struct BlockSpec {
  std::int64_t number;
  int line;
  MotionKind motion;
  Eigen::Vector3d end_mm;
  double feed_mm_per_s;
  double dwell_s;
};

}  // namespace

ProcessData synthetic_process(int flutes) {
  ProcessData data;
  data.header = synthetic_header(flutes);
  data.states.flutes = flutes;
  const double spindle_rad_per_s = 6000.0 * 2.0 * M_PI / 60.0;
  const std::vector<BlockSpec> specs = {
      {10, 2, MotionKind::kNone, {0, 0, 0}, 0.0, 0.0},
      {20, 3, MotionKind::kRapid, {10, 0, -2}, 500.0, 0.0},
      {30, 4, MotionKind::kLinear, {60, 0, -2}, 10.0, 0.0},
      {40, 5, MotionKind::kLinear, {60.02, 0, -2}, 10.0, 0.0},
      {30, 6, MotionKind::kLinear, {80, 0, -2}, 8.0, 0.0},
      {50, 7, MotionKind::kDwell, {80, 0, -2}, 8.0, 0.1},
      {60, 8, MotionKind::kLinear, {85, 0, -2}, 10.0, 0.0},
      {70, 9, MotionKind::kNone, {85, 0, -2}, 10.0, 0.0},
  };
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  double t_s = 0.0;
  double s_total_m = 0.0;
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const BlockSpec& spec = specs[k];
    ProcessBlock b;
    b.block_index = k;
    b.block_number = spec.number;
    b.source_line = spec.line;
    b.motion = spec.motion;
    b.start_m = position_m;
    b.end_m = spec.end_mm * 1e-3;
    const bool moves = spec.motion == MotionKind::kRapid || spec.motion == MotionKind::kLinear;
    b.length_m = moves ? (b.end_m - b.start_m).norm() : 0.0;
    b.s_total_start_m = s_total_m;
    b.feed_m_per_s = spec.feed_mm_per_s * 1e-3;
    b.spindle_speed_rad_per_s = spindle_rad_per_s;
    b.t_start_nominal_s = t_s;
    b.duration_nominal_s = moves ? b.length_m / b.feed_m_per_s : spec.dwell_s;
    b.first_state = 12345;  // the writer computes these
    b.state_count = 678;
    data.blocks.push_back(b);
    position_m = b.end_m;
    t_s += b.duration_nominal_s;
    s_total_m += b.length_m;
  }
  const double end_s = t_s;
  std::size_t block = 0;
  for (std::size_t i = 0;; ++i) {
    const double t = static_cast<double>(i) * data.header.state_period_s;
    if (!(t < end_s)) break;
    while (block + 1 < data.blocks.size() &&
           !(t < data.blocks[block].t_start_nominal_s + data.blocks[block].duration_nominal_s)) {
      ++block;
    }
    const ProcessBlock& b = data.blocks[block];
    const bool moves = b.motion == MotionKind::kRapid || b.motion == MotionKind::kLinear;
    const bool cuts = b.motion == MotionKind::kLinear;
    ProcessState s;
    s.t_nominal_s = t;
    s.block_index = block;
    s.block_number = b.block_number;
    s.s_in_block_m = moves ? std::min(b.length_m, (t - b.t_start_nominal_s) * b.feed_m_per_s) : 0.0;
    s.s_total_m = b.s_total_start_m + s.s_in_block_m;
    const Eigen::Vector3d direction =
        moves ? Eigen::Vector3d((b.end_m - b.start_m).normalized()) : Eigen::Vector3d::Zero();
    s.position_m = b.start_m + direction * s.s_in_block_m;
    s.path_direction = direction;
    s.path_velocity_m_per_s = moves ? b.feed_m_per_s : 0.0;
    s.spindle_speed_rad_per_s = b.spindle_speed_rad_per_s;
    s.feed_per_tooth_m =
        s.path_velocity_m_per_s / (flutes * s.spindle_speed_rad_per_s / (2.0 * M_PI));
    s.engaged = cuts && i % 7 != 0;
    s.axial_depth_m = s.engaged ? 0.002 + 1e-6 * static_cast<double>(i % 5) : 0.0;
    s.radial_depth_m = s.engaged ? 0.006 : 0.0;
    s.entry_angle_rad = s.engaged ? 0.1 * state_value(i, 1) : 0.0;
    s.exit_angle_rad = s.engaged ? -state_value(i, 2) : 0.0;
    s.max_chip_thickness_m = s.engaged ? s.feed_per_tooth_m : 0.0;
    s.mean_force_N = {state_value(i, 3), -state_value(i, 4), 0.5 * state_value(i, 5)};
    s.peak_force_N = {-state_value(i, 6), state_value(i, 7), -0.25 * state_value(i, 8)};
    s.mean_resultant_N = state_value(i, 9);
    s.peak_resultant_N = state_value(i, 10);
    s.mean_torque_Nm = state_value(i, 11);
    s.peak_torque_Nm = state_value(i, 12);
    s.mean_power_W = state_value(i, 13);
    for (int j = 0; j < flutes; ++j) {
      s.tooth_mean_torque_Nm[j] = state_value(i, 20 + j);
      s.tooth_mean_resultant_N[j] = state_value(i, 40 + j);
    }
    s.resultant_gain_N_per_m = state_value(i, 14);
    s.torque_gain_Nm_per_m = -state_value(i, 15);
    s.mrr_m3_per_s = 1e-9 * state_value(i, 16);
    data.states.append(s);
  }
  return data;
}

void expect_same_header(const ProcessHeader& a, const ProcessHeader& b) {
  EXPECT_EQ(a.creator, b.creator);
  EXPECT_EQ(a.creator_version, b.creator_version);
  EXPECT_EQ(a.created_utc, b.created_utc);
  EXPECT_EQ(a.program_name, b.program_name);
  EXPECT_EQ(a.program_text, b.program_text);
  EXPECT_EQ(a.program_sha256, b.program_sha256);
  EXPECT_EQ(a.tool.id, b.tool.id);
  EXPECT_EQ(a.tool.name, b.tool.name);
  EXPECT_EQ(a.tool.shape, b.tool.shape);
  EXPECT_EQ(a.tool.diameter_m, b.tool.diameter_m);
  EXPECT_EQ(a.tool.corner_radius_m, b.tool.corner_radius_m);
  EXPECT_EQ(a.tool.flutes, b.tool.flutes);
  EXPECT_EQ(a.tool.helix_angle_rad, b.tool.helix_angle_rad);
  EXPECT_EQ(a.tool.flute_length_m, b.tool.flute_length_m);
  EXPECT_EQ(a.tool.runout_m, b.tool.runout_m);
  EXPECT_EQ(a.tool.runout_angle_rad, b.tool.runout_angle_rad);
  EXPECT_EQ(a.tool.json, b.tool.json);
  EXPECT_EQ(a.material.name, b.material.name);
  EXPECT_EQ(a.material.Ktc_N_per_m2, b.material.Ktc_N_per_m2);
  EXPECT_EQ(a.material.Krc_N_per_m2, b.material.Krc_N_per_m2);
  EXPECT_EQ(a.material.Kac_N_per_m2, b.material.Kac_N_per_m2);
  EXPECT_EQ(a.material.Kte_N_per_m, b.material.Kte_N_per_m);
  EXPECT_EQ(a.material.Kre_N_per_m, b.material.Kre_N_per_m);
  EXPECT_EQ(a.material.Kae_N_per_m, b.material.Kae_N_per_m);
  EXPECT_EQ(a.material.source, b.material.source);
  EXPECT_EQ(a.stock.min_m, b.stock.min_m);
  EXPECT_EQ(a.stock.max_m, b.stock.max_m);
  EXPECT_EQ(a.raster_resolution_m, b.raster_resolution_m);
  EXPECT_EQ(a.state_period_s, b.state_period_s);
  EXPECT_EQ(a.spindle_direction, b.spindle_direction);
  EXPECT_EQ(a.samples_per_tooth, b.samples_per_tooth);
  EXPECT_EQ(a.options_json, b.options_json);
}

void expect_same_blocks(const std::vector<ProcessBlock>& a, const std::vector<ProcessBlock>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    SCOPED_TRACE("block " + std::to_string(k));
    EXPECT_EQ(a[k].block_index, b[k].block_index);
    EXPECT_EQ(a[k].block_number, b[k].block_number);
    EXPECT_EQ(a[k].source_line, b[k].source_line);
    EXPECT_EQ(a[k].motion, b[k].motion);
    EXPECT_EQ(a[k].start_m, b[k].start_m);
    EXPECT_EQ(a[k].end_m, b[k].end_m);
    EXPECT_EQ(a[k].length_m, b[k].length_m);
    EXPECT_EQ(a[k].s_total_start_m, b[k].s_total_start_m);
    EXPECT_EQ(a[k].feed_m_per_s, b[k].feed_m_per_s);
    EXPECT_EQ(a[k].spindle_speed_rad_per_s, b[k].spindle_speed_rad_per_s);
    EXPECT_EQ(a[k].t_start_nominal_s, b[k].t_start_nominal_s);
    EXPECT_EQ(a[k].duration_nominal_s, b[k].duration_nominal_s);
    EXPECT_EQ(a[k].first_state, b[k].first_state);
    EXPECT_EQ(a[k].state_count, b[k].state_count);
  }
}

void expect_same_states(const StateTable& a, const StateTable& b) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.flutes, b.flutes);
  for (std::size_t i = 0; i < a.size(); ++i) {
    const ProcessState x = a.row(i);
    const ProcessState y = b.row(i);
    SCOPED_TRACE("state " + std::to_string(i));
    EXPECT_EQ(x.t_nominal_s, y.t_nominal_s);
    EXPECT_EQ(x.block_index, y.block_index);
    EXPECT_EQ(x.block_number, y.block_number);
    EXPECT_EQ(x.s_in_block_m, y.s_in_block_m);
    EXPECT_EQ(x.s_total_m, y.s_total_m);
    EXPECT_EQ(x.position_m, y.position_m);
    EXPECT_EQ(x.path_direction, y.path_direction);
    EXPECT_EQ(x.path_velocity_m_per_s, y.path_velocity_m_per_s);
    EXPECT_EQ(x.feed_per_tooth_m, y.feed_per_tooth_m);
    EXPECT_EQ(x.spindle_speed_rad_per_s, y.spindle_speed_rad_per_s);
    EXPECT_EQ(x.engaged, y.engaged);
    EXPECT_EQ(x.axial_depth_m, y.axial_depth_m);
    EXPECT_EQ(x.radial_depth_m, y.radial_depth_m);
    EXPECT_EQ(x.entry_angle_rad, y.entry_angle_rad);
    EXPECT_EQ(x.exit_angle_rad, y.exit_angle_rad);
    EXPECT_EQ(x.max_chip_thickness_m, y.max_chip_thickness_m);
    EXPECT_EQ(x.mean_force_N, y.mean_force_N);
    EXPECT_EQ(x.peak_force_N, y.peak_force_N);
    EXPECT_EQ(x.mean_resultant_N, y.mean_resultant_N);
    EXPECT_EQ(x.peak_resultant_N, y.peak_resultant_N);
    EXPECT_EQ(x.mean_torque_Nm, y.mean_torque_Nm);
    EXPECT_EQ(x.peak_torque_Nm, y.peak_torque_Nm);
    EXPECT_EQ(x.mean_power_W, y.mean_power_W);
    EXPECT_EQ(x.tooth_mean_torque_Nm, y.tooth_mean_torque_Nm);
    EXPECT_EQ(x.tooth_mean_resultant_N, y.tooth_mean_resultant_N);
    EXPECT_EQ(x.resultant_gain_N_per_m, y.resultant_gain_N_per_m);
    EXPECT_EQ(x.torque_gain_Nm_per_m, y.torque_gain_Nm_per_m);
    EXPECT_EQ(x.mrr_m3_per_s, y.mrr_m3_per_s);
    if (::testing::Test::HasFailure()) return;  // one row's report is enough
  }
}

RawFile::RawFile(const std::filesystem::path& path) {
  H5Eget_auto2(H5E_DEFAULT, &old_function_, &old_data_);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  file_ = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (file_ < 0) ADD_FAILURE() << "cannot open " << path;
}

RawFile::~RawFile() {
  if (file_ >= 0) H5Fclose(file_);
  H5Eset_auto2(H5E_DEFAULT, old_function_, old_data_);
}

void RawFile::remove(const std::string& object) {
  EXPECT_GE(H5Ldelete(file_, object.c_str(), H5P_DEFAULT), 0) << object;
}

void RawFile::delete_attribute(const std::string& object, const std::string& name) {
  EXPECT_GE(H5Adelete_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT), 0)
      << object << " " << name;
}

namespace {

hid_t replace_attribute(hid_t file, const std::string& object, const std::string& name, hid_t type,
                        hid_t space) {
  if (H5Aexists_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT) > 0) {
    H5Adelete_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT);
  }
  const hid_t attribute = H5Acreate_by_name(file, object.c_str(), name.c_str(), type, space,
                                            H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  EXPECT_GE(attribute, 0) << object << " " << name;
  return attribute;
}

}  // namespace

void RawFile::set_string_attribute(const std::string& object, const std::string& name,
                                   const std::string& value) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.size() + 1);
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t attribute = replace_attribute(file_, object, name, type, space);
  EXPECT_GE(H5Awrite(attribute, type, value.c_str()), 0);
  H5Aclose(attribute);
  H5Sclose(space);
  H5Tclose(type);
}

void RawFile::set_integer_attribute(const std::string& object, const std::string& name,
                                    std::int64_t value) {
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t attribute = replace_attribute(file_, object, name, H5T_STD_I64LE, space);
  EXPECT_GE(H5Awrite(attribute, H5T_NATIVE_INT64, &value), 0);
  H5Aclose(attribute);
  H5Sclose(space);
}

void RawFile::set_double_attribute(const std::string& object, const std::string& name,
                                   double value) {
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t attribute = replace_attribute(file_, object, name, H5T_IEEE_F64LE, space);
  EXPECT_GE(H5Awrite(attribute, H5T_NATIVE_DOUBLE, &value), 0);
  H5Aclose(attribute);
  H5Sclose(space);
}

void RawFile::set_double_array_attribute(const std::string& object, const std::string& name,
                                         const std::vector<double>& values) {
  const hsize_t n = values.size();
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const hid_t attribute = replace_attribute(file_, object, name, H5T_IEEE_F64LE, space);
  EXPECT_GE(H5Awrite(attribute, H5T_NATIVE_DOUBLE, values.data()), 0);
  H5Aclose(attribute);
  H5Sclose(space);
}

void RawFile::replace_dataset(const std::string& dataset, hid_t type,
                              const std::vector<hsize_t>& dims, const std::vector<double>& values,
                              const std::string& unit) {
  if (H5Lexists(file_, dataset.c_str(), H5P_DEFAULT) > 0) remove(dataset);
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t id =
      H5Dcreate2(file_, dataset.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(id, 0) << dataset;
  std::size_t count = 1;
  for (const hsize_t d : dims) count *= d;
  ASSERT_EQ(values.size(), count) << dataset;
  if (count > 0) {
    ASSERT_GE(H5Dwrite(id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
  }
  H5Dclose(id);
  H5Sclose(space);
  set_string_attribute(dataset, "unit", unit);
}

void RawFile::write_element(const std::string& dataset, hsize_t row, hsize_t column, double value) {
  const hid_t id = H5Dopen2(file_, dataset.c_str(), H5P_DEFAULT);
  ASSERT_GE(id, 0) << dataset;
  const hid_t space = H5Dget_space(id);
  const int rank = H5Sget_simple_extent_ndims(space);
  const hsize_t start[2] = {row, column};
  const hsize_t count[2] = {1, 1};
  const hsize_t one = 1;
  const hid_t memory = H5Screate_simple(1, &one, nullptr);
  ASSERT_GE(H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, count, nullptr), 0);
  (void)rank;
  ASSERT_GE(H5Dwrite(id, H5T_NATIVE_DOUBLE, memory, space, H5P_DEFAULT, &value), 0) << dataset;
  H5Sclose(memory);
  H5Sclose(space);
  H5Dclose(id);
}

std::vector<double> RawFile::read_all(const std::string& dataset) {
  const hid_t id = H5Dopen2(file_, dataset.c_str(), H5P_DEFAULT);
  EXPECT_GE(id, 0) << dataset;
  const hid_t space = H5Dget_space(id);
  std::vector<double> values(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  if (!values.empty()) {
    EXPECT_GE(H5Dread(id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
  }
  H5Sclose(space);
  H5Dclose(id);
  return values;
}

std::vector<std::byte> read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> chars((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> bytes(chars.size());
  for (std::size_t i = 0; i < chars.size(); ++i) bytes[i] = static_cast<std::byte>(chars[i]);
  return bytes;
}

int run_python_check(const std::filesystem::path& expect_json, std::string& output) {
  const std::string script = std::string(DRIVECAL_SOURCE_DIR) + "/tests/process/check_process.py";
  const std::string command =
      "/usr/bin/python3 '" + script + "' '" + expect_json.string() + "' 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return -1;
  std::array<char, 512> buffer{};
  output.clear();
  while (std::fgets(buffer.data(), buffer.size(), pipe) != nullptr) output += buffer.data();
  const int status = ::pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace drivecal::process::testing
