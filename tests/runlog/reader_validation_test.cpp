// read_run_log refuses malformed files with errors that name the file, the object and, for
// values, the row: each case starts from a valid log and breaks one thing with the raw HDF5 API.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <functional>

#include "drivecal/core/error.hpp"
#include "drivecal/runlog/run_log_reader.hpp"
#include "test_support.hpp"

namespace drivecal::runlog {
namespace {

using ::testing::HasSubstr;

// Writes the known log, applies `edit`, reads it; returns the InputError's message.
std::string error_after(const std::function<void(testing::RawFile&)>& edit) {
  testing::TempDir dir;
  const auto path = dir.file("bad.h5");
  testing::write_known_log(path, testing::fast_options());
  {
    testing::RawFile raw(path);
    edit(raw);
  }
  try {
    (void)read_run_log(path);
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_THAT(what, HasSubstr(path.string())) << "the message names the file";
    return what;
  }
  return "accepted";
}

TEST(RunLogReader, RefusesAnotherFormat) {
  EXPECT_THAT(
      error_after([](auto& f) { f.set_string_attribute("/", "format", "drivecal-capture"); }),
      HasSubstr("format is 'drivecal-capture', expected 'drivecal-run'"));
  EXPECT_THAT(error_after([](auto& f) { f.delete_attribute("/", "format"); }),
              HasSubstr("attribute format missing"));
}

TEST(RunLogReader, RefusesANewerFormatVersionAskingForAnUpdate) {
  EXPECT_THAT(error_after([](auto& f) { f.set_integer_attribute("/", "format_version", 2); }),
              HasSubstr("update drivecal"));
}

TEST(RunLogReader, RefusesAMissingTableOrColumn) {
  EXPECT_THAT(error_after([](auto& f) { f.unlink("/blocks"); }),
              HasSubstr("table /blocks missing"));
  EXPECT_THAT(error_after([](auto& f) { f.unlink("/events/message"); }),
              HasSubstr("/events: text dataset 'message' missing"));
  EXPECT_THAT(error_after([](auto& f) { f.unlink("/control/override_written"); }),
              HasSubstr("/control: numeric dataset 'override_written' missing"));
}

TEST(RunLogReader, RefusesAMissingOrWrongUnit) {
  EXPECT_THAT(error_after([](auto& f) { f.delete_attribute("/signals/x", "unit"); }),
              HasSubstr("/signals/x: unit attribute missing"));
  EXPECT_THAT(error_after([](auto& f) { f.set_string_attribute("/signals/x", "unit", "m"); }),
              HasSubstr("/signals/x: unit 'm', expected 'mm'"));
}

TEST(RunLogReader, NamesTheRowWhereTimeDecreases) {
  EXPECT_THAT(error_after([](auto& f) { f.write_value("/signals/time", 812, 0.5); }),
              HasSubstr("/signals/time: row 812: time decreases (0.5 after 0.811)"));
  EXPECT_THAT(error_after([](auto& f) {
                f.write_value("/control/time", 4, std::numeric_limits<double>::infinity());
              }),
              HasSubstr("/control/time: row 4: time is not finite"));
}

TEST(RunLogReader, AcceptsEventsOutOfTimeOrderFromSeveralProducers) {
  // The processing and the control thread both push events: push order, not time order.
  EXPECT_EQ(error_after([](auto& f) { f.write_value("/events/time", 1, -1.0); }), "accepted");
}

TEST(RunLogReader, RefusesRowsDisagreeingWithTheRowsAttribute) {
  EXPECT_THAT(error_after([](auto& f) { f.set_integer_attribute("/control", "rows", 31); }),
              HasSubstr("/control/"));
  EXPECT_THAT(error_after([](auto& f) { f.set_integer_attribute("/control", "rows", 31); }),
              HasSubstr("30 rows, the table's rows attribute says 31"));
}

TEST(RunLogReader, RefusesWrongTypesShapesAndLinks) {
  EXPECT_THAT(error_after([](testing::RawFile& f) {
                const hsize_t dims[2] = {4, 2};
                const hid_t space = H5Screate_simple(2, dims, nullptr);
                const hid_t d = H5Dcreate2(f.id(), "/signals/matrix", H5T_IEEE_F64LE, space,
                                           H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
                H5Dclose(d);
                H5Sclose(space);
              }),
              HasSubstr("/signals/matrix: expected a one-dimensional dataset"));
  EXPECT_THAT(error_after([](testing::RawFile& f) {
                const hsize_t n = 3000;
                const hid_t space = H5Screate_simple(1, &n, nullptr);
                const hid_t d = H5Dcreate2(f.id(), "/signals/counts", H5T_STD_I32LE, space,
                                           H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
                H5Dclose(d);
                H5Sclose(space);
              }),
              HasSubstr("/signals/counts: expected float64 values or strings, found int32"));
  EXPECT_THAT(error_after([](testing::RawFile& f) {
                H5Lcreate_soft("/signals/x", f.id(), "/signals/alias", H5P_DEFAULT, H5P_DEFAULT);
              }),
              HasSubstr("/signals/alias: is a soft link"));
  EXPECT_THAT(error_after([](testing::RawFile& f) {
                H5Lcreate_external("other.h5", "/x", f.id(), "/elsewhere", H5P_DEFAULT,
                                   H5P_DEFAULT);
              }),
              HasSubstr("/elsewhere: is an external link"));
  EXPECT_THAT(error_after([](testing::RawFile& f) {
                const hid_t g =
                    H5Gcreate2(f.id(), "/signals/sub", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
                H5Gclose(g);
              }),
              HasSubstr("/signals/sub: expected a dataset"));
}

TEST(RunLogReader, RefusesGroupsWhoseLinksAreInDenseStorage) {
  // Dense link storage is a fractal heap without checksums; libhdf5 1.10 crashes on damaged ones
  // (found by fuzz_run_log_reader), so the reader does not iterate such groups. A group tracking
  // creation order with HDF5's default phase change (8 links) goes dense at the 9th link.
  EXPECT_THAT(error_after([](testing::RawFile& f) {
                const hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
                H5Pset_link_creation_order(gcpl, H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED);
                const hid_t g = H5Gcreate2(f.id(), "/extra", H5P_DEFAULT, gcpl, H5P_DEFAULT);
                const hsize_t n = 1;
                const hid_t space = H5Screate_simple(1, &n, nullptr);
                for (int i = 0; i < 12; ++i) {
                  const std::string name = "c" + std::to_string(i);
                  const hid_t d = H5Dcreate2(g, name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT,
                                             H5P_DEFAULT, H5P_DEFAULT);
                  H5Dclose(d);
                }
                H5Sclose(space);
                H5Gclose(g);
                H5Pclose(gcpl);
              }),
              HasSubstr("/extra: links stored in HDF5's dense form"));
}

TEST(RunLogReader, RefusesACompleteFlagWithoutTheWriterFinishing) {
  EXPECT_THAT(error_after([](auto& f) { f.delete_attribute("/", "end_time_utc"); }),
              HasSubstr("complete = 1 but the writer did not finish"));
  EXPECT_THAT(error_after([](auto& f) { f.set_integer_attribute("/", "complete", 7); }),
              HasSubstr("complete = 7 is not 0 or 1"));
}

TEST(RunLogReader, RefusesFilesThatAreMissingNotHdf5OrTruncated) {
  testing::TempDir dir;
  EXPECT_THROW((void)read_run_log(dir.file("missing.h5")), IoError);
  const auto text = dir.file("text.h5");
  std::ofstream(text) << "block,tool\n1,3\n";
  try {
    (void)read_run_log(text);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("is not an HDF5 file"));
  }
  const auto good = dir.file("good.h5");
  testing::write_known_log(good, testing::fast_options());
  const auto size = std::filesystem::file_size(good);
  const auto cut = dir.file("cut.h5");
  std::filesystem::copy_file(good, cut);
  std::filesystem::resize_file(cut, size / 2);
  try {
    (void)read_run_log(cut);
    FAIL() << "a truncated file was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(cut.string()));
  }
}

TEST(RunLogReader, ReadsAFileImageLikeTheFile) {
  testing::TempDir dir;
  const auto path = dir.file("run.h5");
  testing::write_known_log(path, testing::fast_options());
  std::ifstream in(path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const RunLog log = read_run_log_image(
      std::span(reinterpret_cast<const std::byte*>(bytes.data()), bytes.size()), "image.h5");
  EXPECT_EQ(log.source, "image.h5");
  EXPECT_EQ(log.table("signals").rows, testing::kSignalRows);
  EXPECT_THROW((void)read_run_log_image({}, "empty"), InputError);
}

}  // namespace
}  // namespace drivecal::runlog
