#include "test_support.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdio>

#include "drivecal/runlog/standard_tables.hpp"

namespace drivecal::runlog::testing {

namespace {
std::atomic<int> counter{0};

std::size_t rows_of(const std::string& table) {
  if (table == kSignalsTable) return kSignalRows;
  if (table == kControlTable) return kControlRows;
  if (table == kEventsTable) return kEventRows;
  return kBlockRows;
}

double rate_of(const std::string& table) {
  if (table == kSignalsTable) return 1000.0;
  if (table == kControlTable) return 10.0;
  return 1.0;
}
}  // namespace

TempDir::TempDir() {
  path_ = std::filesystem::path(DRIVECAL_BINARY_DIR) / "tests" / "runlog_tmp" /
          (std::to_string(::getpid()) + "_" + std::to_string(counter.fetch_add(1)));
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

double known_value(const TableSpec& spec, std::size_t column, std::size_t row) {
  const std::string& name = spec.columns[column].name;
  if (name == "time") return static_cast<double>(row) / rate_of(spec.name);
  if (name == "block") {
    return 10.0 +
           static_cast<double>(row / (rows_of(spec.name) / 3 > 0 ? rows_of(spec.name) / 3 : 1));
  }
  return static_cast<double>(column) * 1000.0 + static_cast<double>(row) * 0.25;
}

std::string known_event_type(std::size_t row) {
  static const char* const types[] = {"tooth_breakage", "tip_loss", "wear", "chatter", "overload"};
  return types[row % 5];
}

std::string known_event_message(std::size_t row) {
  return "Zahn " + std::to_string(row) + " gebrochen \xE2\x80\x93 \xC3\x98 12 mm, block N" +
         std::to_string(10 + row);
}

RunHeader known_header() {
  RunHeader h;
  h.tool_version = "drivecal-monitor 0.5.0-test";
  h.start_time_utc = "2026-12-13T10:30:00Z";
  h.machine = "virtual-tnc 127.0.0.1:19000";
  h.profile_path = "profile.json";
  h.profile_sha256 = std::string(64, 'a');
  h.process_path = "part.h5";
  h.process_sha256 = "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef";
  h.attributes = {{"limits_path", "LIMITS.json"}};
  return h;
}

std::vector<TableSpec> known_tables() {
  return {signals_table(1000.0), control_table(10.0), events_table(), blocks_table()};
}

WriterOptions fast_options() {
  WriterOptions o;
  o.sync_to_disk = false;
  o.flush_interval_s = 0.2;
  o.poll_interval_s = 0.005;
  o.chunk_rows = 256;
  return o;
}

void push_known_rows(RunLogWriter& writer) {
  for (TableId id = 0; id < writer.table_count(); ++id) {
    const TableSpec& spec = writer.spec(id);
    std::vector<double> row(spec.columns.size());
    const std::size_t rows = rows_of(spec.name);
    for (std::size_t i = 0; i < rows; ++i) {
      for (std::size_t j = 0; j < row.size(); ++j) row[j] = known_value(spec, j, i);
      bool ok = false;
      if (spec.text_columns.empty()) {
        ok = writer.push(id, row);
      } else {
        const std::string type = known_event_type(i);
        const std::string message = known_event_message(i);
        const std::string_view texts[] = {type, message};
        ok = writer.push(id, row, texts);
      }
      if (!ok) {
        ADD_FAILURE() << "push refused: table " << spec.name << " row " << i;
        return;
      }
      // Let the writer thread keep up with the small test rings.
      if (i % 1000 == 999) ::usleep(20000);
    }
  }
}

void write_known_log(const std::filesystem::path& path, const WriterOptions& options) {
  RunLogWriter writer(path, known_header(), known_tables(), options);
  push_known_rows(writer);
  writer.close({true, "program finished", {{"summary", "3 blocks, 5 events"}}});
}

RawFile::RawFile(const std::filesystem::path& path) {
  H5Eget_auto2(H5E_DEFAULT, &old_function_, &old_data_);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  file_ = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (file_ < 0) ADD_FAILURE() << "cannot open " << path << " for editing";
}

RawFile::~RawFile() {
  if (file_ >= 0) H5Fclose(file_);
  H5Eset_auto2(H5E_DEFAULT, old_function_, old_data_);
}

void RawFile::delete_attribute(const std::string& object, const std::string& name) {
  if (H5Adelete_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT) < 0) {
    ADD_FAILURE() << "cannot delete attribute " << object << "@" << name;
  }
}

void RawFile::set_string_attribute(const std::string& object, const std::string& name,
                                   const std::string& value) {
  if (H5Aexists_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT) > 0) {
    delete_attribute(object, name);
  }
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.size() + 1);
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate_by_name(file_, object.c_str(), name.c_str(), type, space, H5P_DEFAULT,
                                    H5P_DEFAULT, H5P_DEFAULT);
  if (a < 0 || H5Awrite(a, type, value.c_str()) < 0) ADD_FAILURE() << "cannot write " << name;
  if (a >= 0) H5Aclose(a);
  H5Sclose(space);
  H5Tclose(type);
}

void RawFile::set_integer_attribute(const std::string& object, const std::string& name,
                                    long value) {
  if (H5Aexists_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT) > 0) {
    delete_attribute(object, name);
  }
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate_by_name(file_, object.c_str(), name.c_str(), H5T_STD_I64LE, space,
                                    H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (a < 0 || H5Awrite(a, H5T_NATIVE_LONG, &value) < 0) ADD_FAILURE() << "cannot write " << name;
  if (a >= 0) H5Aclose(a);
  H5Sclose(space);
}

void RawFile::write_value(const std::string& dataset, std::size_t row, double value) {
  const hid_t d = H5Dopen2(file_, dataset.c_str(), H5P_DEFAULT);
  const hid_t space = H5Dget_space(d);
  const hsize_t start = row;
  const hsize_t count = 1;
  const hid_t memory = H5Screate_simple(1, &count, nullptr);
  H5Sselect_hyperslab(space, H5S_SELECT_SET, &start, nullptr, &count, nullptr);
  if (d < 0 || H5Dwrite(d, H5T_NATIVE_DOUBLE, memory, space, H5P_DEFAULT, &value) < 0) {
    ADD_FAILURE() << "cannot write " << dataset << "[" << row << "]";
  }
  H5Sclose(memory);
  H5Sclose(space);
  if (d >= 0) H5Dclose(d);
}

void RawFile::unlink(const std::string& path) {
  if (H5Ldelete(file_, path.c_str(), H5P_DEFAULT) < 0) ADD_FAILURE() << "cannot unlink " << path;
}

int run_python(const std::string& script, const std::vector<std::string>& arguments,
               std::string& output) {
  // Next to this file (also when the tests are built from another project tree).
  const std::filesystem::path here = std::filesystem::path(__FILE__).parent_path();
  std::string command = "/usr/bin/python3 '" + (here / script).string() + "'";
  for (const std::string& a : arguments) command += " '" + a + "'";
  command += " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return -1;
  std::array<char, 512> buffer{};
  output.clear();
  while (std::fgets(buffer.data(), buffer.size(), pipe) != nullptr) output += buffer.data();
  const int status = ::pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace drivecal::runlog::testing
