// The writer: every field survives a round trip; the file appears under its final name only
// when finish() succeeds; bad states and blocks are refused with messages naming them.
#include "drivecal/process/process_writer.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>

#include <fstream>

#include "drivecal/core/error.hpp"
#include "drivecal/process/process_reader.hpp"
#include "test_support.hpp"

namespace drivecal::process {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

WriterOptions fast_options(std::size_t chunk_rows = 4096, int deflate_level = 4) {
  WriterOptions options;
  options.chunk_rows = chunk_rows;
  options.deflate_level = deflate_level;
  options.sync_to_disk = false;
  return options;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

std::string file_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(ProcessWriter, SyntheticProcessHasTheExpectedStructure) {
  // Guards the fixture the other tests rely on: 8 blocks, the short block and the end without
  // states, a dwell of 20 states.
  const ProcessData data = testing::synthetic_process();
  ASSERT_EQ(data.blocks.size(), 8u);
  EXPECT_EQ(data.states.size(), 1624u);  // (20.4 ms + 5 s + 2 ms + 2.4975 s + 0.1 s + 0.5 s) / 5 ms
}

TEST(ProcessWriter, RoundTripsEveryField) {
  TempDir dir;
  const auto path = dir.file("p.h5");
  const ProcessData data = testing::synthetic_process();
  write_process(path, data, fast_options(100));
  const ProcessData back = read_process(path);
  testing::expect_same_header(back.header, data.header);
  testing::expect_same_states(back.states, data.states);
  // Blocks: everything as given except the ranges, which the writer computed.
  ASSERT_EQ(back.blocks.size(), data.blocks.size());
  auto expected = data.blocks;
  for (std::size_t k = 0; k < expected.size(); ++k) {
    expected[k].first_state = back.blocks[k].first_state;
    expected[k].state_count = back.blocks[k].state_count;
  }
  testing::expect_same_blocks(back.blocks, expected);
}

TEST(ProcessWriter, ComputesEachBlocksStateRangeFromTheStates) {
  TempDir dir;
  const auto path = dir.file("p.h5");
  const ProcessData data = testing::synthetic_process();
  write_process(path, data, fast_options());
  const ProcessData back = read_process(path);
  std::vector<std::size_t> count(data.blocks.size(), 0);
  for (const std::size_t k : data.states.block_index) ++count[k];
  std::size_t first = 0;
  for (std::size_t k = 0; k < back.blocks.size(); ++k) {
    SCOPED_TRACE("block " + std::to_string(k));
    EXPECT_EQ(back.blocks[k].state_count, count[k]);
    EXPECT_EQ(back.blocks[k].first_state, first);
    first += count[k];
  }
  EXPECT_EQ(back.blocks[0].state_count, 0u);  // no motion
  EXPECT_EQ(back.blocks[3].state_count, 0u);  // 2 ms long
  EXPECT_EQ(back.blocks[3].first_state, back.blocks[4].first_state);
  EXPECT_EQ(back.blocks[5].state_count, 20u);  // dwell 0.1 s
  EXPECT_EQ(back.blocks[7].first_state, back.states.size());
}

TEST(ProcessWriter, RoundTripsSixteenFlutesUncompressedAndInTinyChunks) {
  TempDir dir;
  for (const auto& [chunk, level] : {std::pair{3, 0}, std::pair{7, 9}, std::pair{5000, 1}}) {
    SCOPED_TRACE("chunk " + std::to_string(chunk) + " level " + std::to_string(level));
    const auto path = dir.file("p" + std::to_string(chunk) + ".h5");
    const ProcessData data = testing::synthetic_process(16);
    write_process(path, data, fast_options(chunk, level));
    const ProcessData back = read_process(path);
    testing::expect_same_states(back.states, data.states);
    EXPECT_EQ(back.states.tooth_mean_resultant_N_at(100, 15),
              data.states.tooth_mean_resultant_N_at(100, 15));
  }
}

TEST(ProcessWriter, CompressesTheStateColumns) {
  TempDir dir;
  const auto path = dir.file("p.h5");
  write_process(path, testing::synthetic_process(), fast_options(256, 6));
  testing::RawFile raw(path);
  const hid_t dataset = H5Dopen2(raw.id(), "/states/mean_force_N", H5P_DEFAULT);
  ASSERT_GE(dataset, 0);
  const hid_t dcpl = H5Dget_create_plist(dataset);
  EXPECT_EQ(H5Pget_layout(dcpl), H5D_CHUNKED);
  hsize_t chunk[2] = {0, 0};
  EXPECT_EQ(H5Pget_chunk(dcpl, 2, chunk), 2);
  EXPECT_EQ(chunk[0], 256u);
  EXPECT_EQ(chunk[1], 3u);
  bool deflate = false;
  for (int f = 0; f < H5Pget_nfilters(dcpl); ++f) {
    unsigned flags = 0;
    std::size_t n = 0;
    if (H5Pget_filter2(dcpl, static_cast<unsigned>(f), &flags, &n, nullptr, 0, nullptr, nullptr) ==
        H5Z_FILTER_DEFLATE) {
      deflate = true;
    }
  }
  EXPECT_TRUE(deflate);
  H5Pclose(dcpl);
  H5Dclose(dataset);
}

TEST(ProcessWriter, ReadsTheSameFromAFileImage) {
  TempDir dir;
  const auto path = dir.file("p.h5");
  const ProcessData data = testing::synthetic_process();
  write_process(path, data, fast_options());
  const auto bytes = testing::read_bytes(path);
  const ProcessData back = read_process_image(bytes, "image.h5");
  testing::expect_same_states(back.states, data.states);
  EXPECT_EQ(back.header.program_text, data.header.program_text);
}

TEST(ProcessWriter, PublishesNothingUntilFinish) {
  TempDir dir;
  const auto path = dir.file("p.h5");
  const ProcessData data = testing::synthetic_process();
  auto writer = ProcessWriter::create(path, data.header, fast_options(16));
  for (std::size_t i = 0; i < 100; ++i) writer.append(data.states.row(i));
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_TRUE(std::filesystem::exists(writer.temporary_path()));
  EXPECT_EQ(writer.temporary_path(), dir.file("p.h5.tmp"));
  EXPECT_EQ(writer.rows(), 100u);
  for (std::size_t i = 100; i < data.states.size(); ++i) writer.append(data.states.row(i));
  writer.finish(data.blocks);
  EXPECT_TRUE(writer.finished());
  EXPECT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(dir.file("p.h5.tmp")));
  EXPECT_EQ(read_process(path).states.size(), data.states.size());
}

TEST(ProcessWriter, LeavesNoFileWhenTheSimulationFails) {
  TempDir dir;
  const auto path = dir.file("p.h5");
  const ProcessData data = testing::synthetic_process();
  try {
    auto writer = ProcessWriter::create(path, data.header, fast_options(16));
    for (std::size_t i = 0; i < 500; ++i) writer.append(data.states.row(i));
    throw std::runtime_error("simulation failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(dir.file("p.h5.tmp")));
}

TEST(ProcessWriter, KeepsAnOlderFileUntouchedOnAbortAndReplacesItOnFinish) {
  TempDir dir;
  const auto path = dir.file("p.h5");
  std::ofstream(path) << "older result";
  const ProcessData data = testing::synthetic_process();
  {
    auto writer = ProcessWriter::create(path, data.header, fast_options());
    for (std::size_t i = 0; i < 10; ++i) writer.append(data.states.row(i));
    writer.abort();
    EXPECT_FALSE(std::filesystem::exists(writer.temporary_path()));
    EXPECT_THROW(writer.append(data.states.row(10)), Error);
  }
  EXPECT_EQ(file_text(path), "older result");
  write_process(path, data, fast_options());
  EXPECT_EQ(read_process(path).states.size(), data.states.size());
}

TEST(ProcessWriter, ReplacesALeftoverTemporaryFile) {
  TempDir dir;
  const auto path = dir.file("p.h5");
  std::ofstream(dir.file("p.h5.tmp")) << "half a file of a killed run";
  const ProcessData data = testing::synthetic_process();
  write_process(path, data, fast_options());
  EXPECT_EQ(read_process(path).states.size(), data.states.size());
  EXPECT_FALSE(std::filesystem::exists(dir.file("p.h5.tmp")));
}

TEST(ProcessWriter, FailedFinishLeavesNoFile) {
  TempDir dir;
  const auto path = dir.file("p.h5");
  const ProcessData data = testing::synthetic_process();
  auto blocks = data.blocks;
  blocks[2].block_number = 31;  // the states say 30
  auto writer = ProcessWriter::create(path, data.header, fast_options());
  for (std::size_t i = 0; i < data.states.size(); ++i) writer.append(data.states.row(i));
  const std::string message = message_of([&] { writer.finish(blocks); });
  EXPECT_THAT(message, HasSubstr("p.h5: /states/block_number"));
  EXPECT_THAT(message, HasSubstr("block 2 has number 31"));
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(dir.file("p.h5.tmp")));
  EXPECT_THROW(writer.finish(data.blocks), Error);  // closed
}

TEST(ProcessWriter, RefusesAnOutOfOrderStateAndStaysUsable) {
  TempDir dir;
  const auto path = dir.file("p.h5");
  const ProcessData data = testing::synthetic_process();
  auto writer = ProcessWriter::create(path, data.header, fast_options(8));
  for (std::size_t i = 0; i < 50; ++i) writer.append(data.states.row(i));
  ProcessState repeated = data.states.row(49);
  EXPECT_THAT(message_of([&] { writer.append(repeated); }),
              HasSubstr("p.h5: /states/t_nominal_s: row 50: time 0.245 s is off the state grid"));
  ProcessState backwards = data.states.row(50);
  backwards.s_total_m = data.states.s_total_m[49] - 1e-3;
  EXPECT_THAT(message_of([&] { writer.append(backwards); }),
              HasSubstr("/states/s_total_m: row 50: path length"));
  ProcessState nan = data.states.row(50);
  nan.mean_force_N.y() = std::nan("");
  EXPECT_THAT(message_of([&] { writer.append(nan); }),
              HasSubstr("/states/mean_force_N: row 50: component 1 is nan"));
  ProcessState tooth = data.states.row(50);
  tooth.tooth_mean_resultant_N[2] = -1.0;
  EXPECT_THAT(message_of([&] { writer.append(tooth); }),
              HasSubstr("/states/tooth_mean_resultant_N: row 50: tooth 2"));
  ProcessState direction = data.states.row(50);
  direction.path_direction = {0.5, 0.0, 0.0};
  EXPECT_THAT(message_of([&] { writer.append(direction); }),
              HasSubstr("/states/path_direction: row 50: length 0.5"));
  EXPECT_EQ(writer.rows(), 50u);
  for (std::size_t i = 50; i < data.states.size(); ++i) writer.append(data.states.row(i));
  writer.finish(data.blocks);
  testing::expect_same_states(read_process(path).states, data.states);
}

TEST(ProcessWriter, RefusesStatesThatDoNotFitTheBlocks) {
  TempDir dir;
  const ProcessData data = testing::synthetic_process();
  {
    auto blocks = data.blocks;
    blocks.pop_back();
    blocks.pop_back();
    blocks.pop_back();  // the states reach block 6
    EXPECT_THAT(message_of([&] {
                  auto w = ProcessWriter::create(dir.file("a.h5"), data.header, fast_options());
                  for (std::size_t i = 0; i < data.states.size(); ++i) w.append(data.states.row(i));
                  w.finish(blocks);
                }),
                HasSubstr("a.h5: /states/block_index: row 1504: block 5 outside the blocks "
                          "table (5 blocks)"));
  }
  {
    auto blocks = data.blocks;
    blocks[2].length_m = 0.01;  // the states go to 50 mm
    EXPECT_THAT(message_of([&] {
                  auto w = ProcessWriter::create(dir.file("b.h5"), data.header, fast_options());
                  for (std::size_t i = 0; i < data.states.size(); ++i) w.append(data.states.row(i));
                  w.finish(blocks);
                }),
                HasSubstr("b.h5: /blocks/s_total_start_m: row 3"));
  }
  {
    auto blocks = data.blocks;
    blocks[4].block_index = 5;
    EXPECT_THAT(message_of([&] {
                  auto w = ProcessWriter::create(dir.file("c.h5"), data.header, fast_options());
                  w.finish(blocks);
                }),
                HasSubstr("c.h5: /blocks/block_index: row 4: holds 5, expected 4"));
  }
  EXPECT_FALSE(std::filesystem::exists(dir.file("a.h5")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("b.h5")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("c.h5")));
}

TEST(ProcessWriter, RefusesAnInvalidHeaderBeforeCreatingAnything) {
  TempDir dir;
  const auto path = dir.file("p.h5");
  ProcessHeader header = testing::synthetic_header();
  header.tool.diameter_m = 0.0;
  EXPECT_THAT(message_of([&] { ProcessWriter::create(path, header, fast_options()); }),
              HasSubstr("p.h5: /tool: diameter_m is 0, expected a finite value > 0"));
  header = testing::synthetic_header();
  header.program_sha256 = "ABC";
  EXPECT_THAT(message_of([&] { ProcessWriter::create(path, header, fast_options()); }),
              HasSubstr("p.h5: /program: sha256 'ABC' is not 64 lowercase hex digits"));
  header = testing::synthetic_header();
  header.tool.flutes = 17;
  EXPECT_THAT(message_of([&] { ProcessWriter::create(path, header, fast_options()); }),
              HasSubstr("p.h5: /tool: flutes is 17, expected 1..16"));
  header = testing::synthetic_header();
  header.stock.max_m.z() = header.stock.min_m.z();
  EXPECT_THAT(message_of([&] { ProcessWriter::create(path, header, fast_options()); }),
              HasSubstr("p.h5: /stock: max_m.z"));
  header = testing::synthetic_header();
  header.state_period_s = -0.005;
  EXPECT_THAT(message_of([&] { ProcessWriter::create(path, header, fast_options()); }),
              HasSubstr("p.h5: /simulation: state_period_s"));
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(dir.file("p.h5.tmp")));
}

TEST(ProcessWriter, RefusesBadOptions) {
  WriterOptions options;
  options.chunk_rows = 0;
  EXPECT_THAT(message_of([&] { options.validate(); }), HasSubstr("chunk_rows"));
  options = {};
  options.deflate_level = 10;
  EXPECT_THAT(message_of([&] { options.validate(); }), HasSubstr("deflate_level"));
}

TEST(ProcessWriter, WritesAProcessWithoutStates) {
  TempDir dir;
  const auto path = dir.file("p.h5");
  ProcessData data = testing::synthetic_process();
  data.states.clear();
  write_process(path, data, fast_options());
  const ProcessData back = read_process(path);
  EXPECT_TRUE(back.states.empty());
  ASSERT_EQ(back.blocks.size(), 8u);
  for (const ProcessBlock& b : back.blocks) {
    EXPECT_EQ(b.state_count, 0u);
    EXPECT_EQ(b.first_state, 0u);
  }
}

TEST(ProcessWriter, UnwritableFolderIsAnIoError) {
  const ProcessData data = testing::synthetic_process();
  EXPECT_THROW(ProcessWriter::create("/proc/no-such-dir/p.h5", data.header, fast_options()),
               IoError);
}

}  // namespace
}  // namespace drivecal::process
