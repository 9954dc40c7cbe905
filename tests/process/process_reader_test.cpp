// The reader refuses every kind of malformed process file with a message naming the file, the
// object (dataset or attribute) and, for values, the row. The malformed files are made from a
// valid one with the raw HDF5 C API.
#include "drivecal/process/process_reader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <fstream>
#include <functional>

#include "drivecal/core/error.hpp"
#include "drivecal/process/process_writer.hpp"
#include "test_support.hpp"

namespace drivecal::process {
namespace {

using ::testing::HasSubstr;
using testing::RawFile;
using testing::TempDir;

struct MalformedCase {
  std::string name;
  std::function<void(RawFile&, std::size_t rows)> edit;
  std::vector<std::string> expected;  // substrings of the message
};

void PrintTo(const MalformedCase& c, std::ostream* os) { *os << c.name; }

std::vector<double> ramp(std::size_t n, double step) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = step * static_cast<double>(i);
  return v;
}

const std::vector<MalformedCase>& malformed_cases() {
  static const std::vector<MalformedCase> cases = {
      {"MissingStateDataset",
       [](RawFile& f, std::size_t) { f.remove("/states/mean_force_N"); },
       {"p.h5: /states/mean_force_N: dataset missing"}},
      {"MissingBlockDataset",
       [](RawFile& f, std::size_t) { f.remove("/blocks/length_m"); },
       {"p.h5: /blocks/length_m: dataset missing"}},
      {"MissingGroup",
       [](RawFile& f, std::size_t) { f.remove("/material"); },
       {"p.h5: /material: group missing"}},
      {"MissingProgram",
       [](RawFile& f, std::size_t) { f.remove("/program"); },
       {"p.h5: /program: dataset missing"}},
      {"MissingToolAttribute",
       [](RawFile& f, std::size_t) { f.delete_attribute("/tool", "diameter_m"); },
       {"p.h5: /tool: diameter_m attribute missing"}},
      {"MissingUnit",
       [](RawFile& f, std::size_t) { f.delete_attribute("/states/mrr_m3_per_s", "unit"); },
       {"p.h5: /states/mrr_m3_per_s: unit attribute missing"}},
      {"WrongUnit",
       [](RawFile& f, std::size_t) { f.set_string_attribute("/states/position_m", "unit", "mm"); },
       {"p.h5: /states/position_m: unit is 'mm', the format fixes 'm'"}},
      {"WrongFormat",
       [](RawFile& f, std::size_t) { f.set_string_attribute("/", "format", "drivecal-capture"); },
       {"p.h5: /: format is 'drivecal-capture', expected 'drivecal-process'"}},
      {"NewerVersion",
       [](RawFile& f, std::size_t) { f.set_integer_attribute("/", "format_version", 2); },
       {"p.h5: /: format_version 2 is newer than this drivecal reads"}},
      {"VersionAsString",
       [](RawFile& f, std::size_t) { f.set_string_attribute("/", "format_version", "1"); },
       {"p.h5: /: attribute format_version: expected an integer, found string"}},
      {"FlutesAsFloat",
       [](RawFile& f, std::size_t) { f.set_double_attribute("/tool", "flutes", 3.0); },
       {"p.h5: /tool: attribute flutes: expected an integer, found float64"}},
      {"NanToolAttribute",
       [](RawFile& f, std::size_t) { f.set_double_attribute("/tool", "helix_angle_rad", NAN); },
       {"p.h5: /tool: helix_angle_rad is nan, expected a finite value"}},
      {"NegativeResolution",
       [](RawFile& f, std::size_t) {
         f.set_double_attribute("/simulation", "raster_resolution_m", -1.0);
       },
       {"p.h5: /simulation: raster_resolution_m is -1"}},
      {"StockWithTwoValues",
       [](RawFile& f, std::size_t) {
         f.set_double_array_attribute("/stock", "min_m", {0.0, 0.0});
       },
       {"p.h5: /stock: attribute min_m: expected three values"}},
      {"BadSha256",
       [](RawFile& f, std::size_t) { f.set_string_attribute("/program", "sha256", "xyz"); },
       {"p.h5: /program: sha256 'xyz' is not 64 lowercase hex digits"}},
      {"StateColumnOneDimensional",
       [](RawFile& f, std::size_t n) {
         f.replace_dataset("/states/mean_force_N", H5T_IEEE_F64LE, {n}, ramp(n, 1.0), "N");
       },
       {"p.h5: /states/mean_force_N: shape (1624), expected (1624, 3)"}},
      {"ToothColumnTooNarrow",
       [](RawFile& f, std::size_t n) {
         f.replace_dataset("/states/tooth_mean_torque_Nm", H5T_IEEE_F64LE, {n, 2}, ramp(2 * n, 1.0),
                           "N*m");
       },
       {"p.h5: /states/tooth_mean_torque_Nm: shape (1624, 2), expected (1624, 3)"}},
      {"StateColumnShort",
       [](RawFile& f, std::size_t n) {
         f.replace_dataset("/states/s_total_m", H5T_IEEE_F64LE, {n - 1}, ramp(n - 1, 1e-5), "m");
       },
       {"p.h5: /states/s_total_m: shape (1623), expected (1624)"}},
      {"ScalarDataset",
       [](RawFile& f, std::size_t) {
         f.replace_dataset("/states/mrr_m3_per_s", H5T_IEEE_F64LE, {}, {0.0}, "m^3/s");
       },
       {"p.h5: /states/mrr_m3_per_s: shape a scalar, expected (1624)"}},
      {"FloatTimeAsFloat32",
       [](RawFile& f, std::size_t n) {
         f.replace_dataset("/states/mean_power_W", H5T_IEEE_F32LE, {n}, ramp(n, 1.0), "W");
       },
       {"p.h5: /states/mean_power_W: expected float64 values, found float32"}},
      {"IndexAsFloat",
       [](RawFile& f, std::size_t n) {
         f.replace_dataset("/states/block_index", H5T_IEEE_F64LE, {n}, std::vector<double>(n, 2.0),
                           "1");
       },
       {"p.h5: /states/block_index: expected integer values, found float64"}},
      {"TimeOffTheGrid",
       [](RawFile& f, std::size_t) { f.write_element("/states/t_nominal_s", 812, 0, 4.055); },
       {"p.h5: /states/t_nominal_s: row 812: time 4.055 s is off the state grid"}},
      {"TimeNan",
       [](RawFile& f, std::size_t) { f.write_element("/states/t_nominal_s", 3, 0, NAN); },
       {"p.h5: /states/t_nominal_s: row 3: value nan is not finite"}},
      {"PathGoesBack",
       [](RawFile& f, std::size_t) { f.write_element("/states/s_total_m", 500, 0, 0.0); },
       {"p.h5: /states/s_total_m: row 500: path length 0 m below"}},
      {"PathInBlockGoesBack",
       [](RawFile& f, std::size_t) { f.write_element("/states/s_in_block_m", 600, 0, 1e-3); },
       {"p.h5: /states/s_in_block_m: row 600: path length 0.001 m below"}},
      {"BlockIndexOutOfRange",
       [](RawFile& f, std::size_t n) { f.write_element("/states/block_index", n - 1, 0, 99.0); },
       {"p.h5: /states/block_index: row 1623: block 99 outside the blocks table (8 blocks)"}},
      {"BlockIndexNegative",
       [](RawFile& f, std::size_t) { f.write_element("/states/block_index", 5, 0, -1.0); },
       {"p.h5: /states/block_index: row 5: value -1, expected an index >= 0"}},
      {"BlockIndexGoesBack",
       [](RawFile& f, std::size_t) { f.write_element("/states/block_index", 1100, 0, 1.0); },
       {"p.h5: /states/block_index: row 1100: block 1 after block 4"}},
      {"BlockNumberDisagrees",
       [](RawFile& f, std::size_t) { f.write_element("/states/block_number", 10, 0, 31.0); },
       {"p.h5: /states/block_number: row 10: number 31, but block 2 has number 30"}},
      {"NanForce",
       [](RawFile& f, std::size_t) { f.write_element("/states/mean_force_N", 77, 2, NAN); },
       {"p.h5: /states/mean_force_N: row 77: component 2 is nan"}},
      {"InfiniteTorque",
       [](RawFile& f, std::size_t) { f.write_element("/states/mean_torque_Nm", 7, 0, INFINITY); },
       {"p.h5: /states/mean_torque_Nm: row 7: value inf is not finite"}},
      {"NegativeDepth",
       [](RawFile& f, std::size_t) { f.write_element("/states/axial_depth_m", 9, 0, -1e-3); },
       {"p.h5: /states/axial_depth_m: row 9: value -0.001 is negative"}},
      {"NanToothValue",
       [](RawFile& f, std::size_t) { f.write_element("/states/tooth_mean_torque_Nm", 20, 1, NAN); },
       {"p.h5: /states/tooth_mean_torque_Nm: row 20: tooth 1"}},
      {"EngagedNotAFlag",
       [](RawFile& f, std::size_t) { f.write_element("/states/engaged", 11, 0, 2.0); },
       {"p.h5: /states/engaged: row 11: value 2, expected 0 or 1"}},
      {"UnknownMotionCode",
       [](RawFile& f, std::size_t) { f.write_element("/blocks/motion", 3, 0, 9.0); },
       {"p.h5: /blocks/motion: row 3: value 9, expected a motion code 0..5"}},
      {"FirstStateWrong",
       [](RawFile& f, std::size_t) { f.write_element("/blocks/first_state", 4, 0, 1000.0); },
       {"p.h5: /blocks/first_state: row 4: holds 1000, but the block's states begin at row"}},
      {"StateCountWrong",
       [](RawFile& f, std::size_t) { f.write_element("/blocks/state_count", 5, 0, 19.0); },
       {"p.h5: /blocks/state_count: row 5: holds 19, but 20 rows"}},
      {"BlockRowsOutOfOrder",
       [](RawFile& f, std::size_t) { f.write_element("/blocks/block_index", 2, 0, 7.0); },
       {"p.h5: /blocks/block_index: row 2: holds 7, expected 2"}},
      {"BlockPathLengthsDoNotChain",
       [](RawFile& f, std::size_t) { f.write_element("/blocks/s_total_start_m", 6, 0, 1.0); },
       {"p.h5: /blocks/s_total_start_m: row 6: path length 1 m, expected"}},
      {"StateBeyondItsBlock",
       [](RawFile& f, std::size_t) { f.write_element("/states/s_in_block_m", 1004, 0, 0.06); },
       {"p.h5: /states/s_in_block_m: row 1004: path length 0.06 m beyond the block's length "
        "0.05 m"}},
      {"BlocksColumnLengthsDiffer",
       [](RawFile& f, std::size_t) {
         f.replace_dataset("/blocks/feed_m_per_s", H5T_IEEE_F64LE, {7}, ramp(7, 1e-3), "m/s");
       },
       {"p.h5: /blocks/feed_m_per_s: shape (7), expected (8)"}},
      {"StatesGroupIsADataset",
       [](RawFile& f, std::size_t) {
         f.remove("/states");
         f.replace_dataset("/states", H5T_IEEE_F64LE, {1}, {0.0}, "1");
       },
       {"p.h5: /states: expected a group"}},
  };
  return cases;
}

class ReaderRejects : public ::testing::TestWithParam<MalformedCase> {};

TEST_P(ReaderRejects, MalformedFileNamingTheObject) {
  TempDir dir;
  const auto path = dir.file("p.h5");
  const ProcessData data = testing::synthetic_process();
  ASSERT_EQ(data.states.size(), 1624u);  // the expected messages below count on it
  WriterOptions options;
  options.sync_to_disk = false;
  write_process(path, data, options);
  ASSERT_NO_THROW(read_process(path));
  {
    RawFile raw(path);
    GetParam().edit(raw, data.states.size());
  }
  std::string message;
  try {
    read_process(path);
    message = "(no error)";
  } catch (const InputError& e) {
    message = e.what();
  } catch (const Error& e) {
    message = std::string("(not an InputError) ") + e.what();
  }
  const auto& expected = GetParam().expected;
  // The first part names the file by its full path.
  EXPECT_THAT(message, HasSubstr(dir.path().string() + "/" + expected.front()));
  for (std::size_t k = 1; k < expected.size(); ++k) EXPECT_THAT(message, HasSubstr(expected[k]));
}

INSTANTIATE_TEST_SUITE_P(MalformedFiles, ReaderRejects, ::testing::ValuesIn(malformed_cases()),
                         [](const ::testing::TestParamInfo<MalformedCase>& c) {
                           return c.param.name;
                         });

TEST(ProcessReader, MissingFileIsAnIoError) {
  TempDir dir;
  EXPECT_THROW(read_process(dir.file("absent.h5")), IoError);
  EXPECT_THROW(read_process(dir.path()), IoError);
}

TEST(ProcessReader, NonHdf5FileIsAnInputErrorNamingIt) {
  TempDir dir;
  const auto path = dir.file("notes.h5");
  std::ofstream(path) << "N10 G1 X10\n";
  try {
    read_process(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("notes.h5: is not an HDF5 file"));
  }
}

TEST(ProcessReader, TruncatedImageIsRejected) {
  TempDir dir;
  const auto path = dir.file("p.h5");
  WriterOptions options;
  options.sync_to_disk = false;
  write_process(path, testing::synthetic_process(), options);
  auto bytes = testing::read_bytes(path);
  bytes.resize(bytes.size() / 2);
  EXPECT_THROW(read_process_image(bytes, "half.h5"), InputError);
  EXPECT_THROW(read_process_image(std::span<const std::byte>(bytes.data(), 4), "tiny.h5"),
               InputError);
}

TEST(ProcessReader, RefusesMoreStatesThanTheOptionsAllow) {
  TempDir dir;
  const auto path = dir.file("p.h5");
  WriterOptions options;
  options.sync_to_disk = false;
  write_process(path, testing::synthetic_process(), options);
  ReadOptions limits;
  limits.max_states = 1000;
  try {
    read_process(path, limits);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(std::string(e.what()),
                HasSubstr("/states/t_nominal_s: holds 1624 rows, more than 1000"));
  }
}

TEST(ProcessReader, ReadsAVariableLengthProgramAsOtherToolsWriteIt) {
  TempDir dir;
  const auto path = dir.file("p.h5");
  WriterOptions options;
  options.sync_to_disk = false;
  write_process(path, testing::synthetic_process(), options);
  {
    RawFile raw(path);
    raw.remove("/program");
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t dataset =
        H5Dcreate2(raw.id(), "/program", type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const char* text = testing::kProgramText;
    ASSERT_GE(H5Dwrite(dataset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, &text), 0);
    H5Dclose(dataset);
    H5Sclose(space);
    H5Tclose(type);
    raw.set_string_attribute("/program", "name", "PART.nc");
    raw.set_string_attribute("/program", "sha256", testing::kProgramSha256);
  }
  EXPECT_EQ(read_process(path).header.program_text, testing::kProgramText);
}

}  // namespace
}  // namespace drivecal::process
