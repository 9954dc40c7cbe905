#include "drivecal/runlog/run_log_reader.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <system_error>

#include "drivecal/core/error.hpp"
#include "drivecal/hdf5/support.hpp"
#include "drivecal/runlog/standard_tables.hpp"
#include "drivecal/runlog/table_spec.hpp"
#include "format.hpp"

namespace drivecal::runlog {

bool TableData::has(std::string_view column) const noexcept {
  return std::any_of(columns.begin(), columns.end(),
                     [&](const ColumnData& c) { return c.name == column; });
}

bool TableData::has_text(std::string_view column) const noexcept {
  return std::any_of(text_columns.begin(), text_columns.end(),
                     [&](const TextColumnData& c) { return c.name == column; });
}

const std::vector<double>& TableData::values(std::string_view column) const {
  for (const ColumnData& c : columns) {
    if (c.name == column) return c.values;
  }
  throw InputError("no numeric column '" + std::string(column) + "'", "/" + name);
}

const std::vector<std::string>& TableData::texts(std::string_view column) const {
  for (const TextColumnData& c : text_columns) {
    if (c.name == column) return c.values;
  }
  throw InputError("no text column '" + std::string(column) + "'", "/" + name);
}

const std::string& TableData::unit(std::string_view column) const {
  for (const ColumnData& c : columns) {
    if (c.name == column) return c.unit;
  }
  throw InputError("no numeric column '" + std::string(column) + "'", "/" + name);
}

bool RunLog::has_table(std::string_view name) const noexcept {
  return std::any_of(tables.begin(), tables.end(),
                     [&](const TableData& t) { return t.name == name; });
}

const TableData& RunLog::table(std::string_view name) const {
  for (const TableData& t : tables) {
    if (t.name == name) return t;
  }
  throw InputError("table /" + std::string(name) + " missing", source);
}

namespace {

using hdf5::Handle;

constexpr const char* kClearStatusFlagsProperty = "clear_status_flags";
constexpr std::size_t kCoreIncrementBytes = 1 << 16;
std::atomic<unsigned long> image_counter{0};

Handle open_image(std::span<const std::byte> image, bool clear_status_flags) {
  Handle fapl = hdf5::plist_handle(H5Pcreate(H5P_FILE_ACCESS));
  if (!fapl || H5Pset_fapl_core(fapl.get(), kCoreIncrementBytes, 0) < 0 ||
      H5Pset_file_image(fapl.get(), const_cast<std::byte*>(image.data()), image.size()) < 0) {
    return {};
  }
  if (clear_status_flags) {
    hbool_t clear = 1;
    if (H5Pset(fapl.get(), kClearStatusFlagsProperty, &clear) < 0) return {};
  }
  const std::string name = "drivecal-run-image-" + std::to_string(image_counter.fetch_add(1));
  return hdf5::file_handle(
      H5Fopen(name.c_str(), clear_status_flags ? H5F_ACC_RDWR : H5F_ACC_RDONLY, fapl.get()));
}

std::string number_text(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.10g", value);
  return buffer;
}

struct RequiredTable {
  std::string_view name;
  std::vector<std::string_view> columns;
  std::vector<std::string_view> text_columns;
};

const std::vector<RequiredTable>& required_tables() {
  static const std::vector<RequiredTable> tables = {
      {kSignalsTable, {"time", "block"}, {}},
      {kControlTable, {"time", "override_written", "override_effective"}, {}},
      {kEventsTable, {"time"}, {"type", "message"}},
      {kBlocksTable, {"block", "tool"}, {}},
  };
  return tables;
}

// A dataset found in a table, before its values are read.
struct Found {
  std::string name;
  std::string where;
  Handle dataset;
  Handle type;
  bool text = false;
  std::string unit;
  std::size_t length = 0;
};

class Validator {
 public:
  Validator(hid_t file, std::string source, const ReadOptions& options,
            const hdf5::GlobalHeapGuard& heap, std::vector<std::string> warnings)
      : file_(file), options_(options), heap_(heap) {
    log_.source = std::move(source);
    log_.warnings = std::move(warnings);
  }

  RunLog run() && {
    read_root();
    const std::string root_where = log_.source + ": /";
    Handle root = hdf5::group_handle(H5Gopen2(file_, "/", H5P_DEFAULT));
    if (!root) {
      throw InputError("cannot open the root group (" + hdf5::last_hdf5_error() + ")", root_where);
    }
    require_compact_links(root.get(), root_where);
    const auto links = hdf5::list_links(root.get(), root_where, options_.max_tables + 1);
    if (links.size() > options_.max_tables) {
      throw InputError("more than " + std::to_string(options_.max_tables) + " tables", root_where);
    }
    bool all_have_rows = true;
    for (const hdf5::LinkEntry& link : links) {
      const std::string where = log_.source + ": /" + link.name;
      require_hard_link(link, where);
      if (hdf5::object_type(file_, link.name) != H5O_TYPE_GROUP) {
        throw InputError("expected a group (a table), found another object", where,
                         "a run log holds one group per table at its root");
      }
      bool had_rows = false;
      log_.tables.push_back(read_table(link.name, where, had_rows));
      all_have_rows = all_have_rows && had_rows;
    }
    for (const RequiredTable& r : required_tables()) {
      if (!log_.has_table(r.name)) {
        throw InputError("table /" + std::string(r.name) + " missing", log_.source,
                         "a drivecal-run file has the tables signals, control, events, blocks");
      }
      const TableData& t = log_.table(r.name);
      for (const std::string_view c : r.columns) {
        if (!t.has(c)) {
          throw InputError("numeric dataset '" + std::string(c) + "' missing",
                           log_.source + ": /" + t.name);
        }
      }
      for (const std::string_view c : r.text_columns) {
        if (!t.has_text(c)) {
          throw InputError("text dataset '" + std::string(c) + "' missing",
                           log_.source + ": /" + t.name);
        }
      }
    }
    log_.finished = !log_.end_time_utc.empty() && all_have_rows;
    if (!log_.finished && log_.complete) {
      throw InputError(
          "complete = 1 but the writer did not finish the file (no end_time_utc or "
          "rows attributes)",
          root_where);
    }
    if (!log_.finished) {
      log_.warnings.push_back(log_.source +
                              ": the writer did not close the file (killed, crashed or still "
                              "writing): the tables end at its last flush");
    }
    return std::move(log_);
  }

 private:
  static void require_hard_link(const hdf5::LinkEntry& link, const std::string& where) {
    if (link.type != H5L_TYPE_HARD) {
      throw InputError(link.type == H5L_TYPE_SOFT       ? "is a soft link"
                       : link.type == H5L_TYPE_EXTERNAL ? "is an external link"
                                                        : "is not a hard link",
                       where, "a run log holds its groups and datasets directly");
    }
  }

  // Links in dense storage live in a fractal heap without checksums, and libhdf5 1.10 crashes on
  // damaged ones while iterating (found by fuzz_run_log_reader): such groups are not listed.
  // drivecal's writer keeps every link compact (in the checksummed object header).
  static void require_compact_links(hid_t group, const std::string& where) {
    H5G_info_t info{};
    if (H5Gget_info(group, &info) < 0) {
      throw InputError("group information unreadable (" + hdf5::last_hdf5_error() + ")", where);
    }
    if (info.storage_type == H5G_STORAGE_TYPE_DENSE) {
      throw InputError(
          "links stored in HDF5's dense form (a fractal heap without checksums, which libhdf5 "
          "1.10 cannot read safely)",
          where, "drivecal writes run logs with compact links; this file was not written by it");
    }
  }

  std::string string_attribute(hid_t obj, const char* name, const std::string& where,
                               bool required) {
    if (!hdf5::has_attribute(obj, name, where)) {
      if (required) throw InputError(std::string("attribute ") + name + " missing", where);
      return {};
    }
    return hdf5::read_string_attribute(obj, name, where, heap_);
  }

  bool is_string_attribute(hid_t obj, const std::string& name, const std::string& where) {
    hdf5::OpenedAttribute a = hdf5::open_single(obj, name, where);
    return H5Tget_class(a.type.get()) == H5T_STRING;
  }

  void read_root() {
    const std::string where = log_.source + ": /";
    const hid_t root = file_;
    if (!hdf5::has_attribute(root, detail::kAttrFormat, where)) {
      throw InputError("attribute format missing", where,
                       "not a drivecal run log (format = \"drivecal-run\")");
    }
    const std::string format = hdf5::read_string_attribute(root, detail::kAttrFormat, where, heap_);
    if (format != detail::kFormat) {
      throw InputError(
          "format is '" + format + "', expected '" + std::string(detail::kFormat) + "'", where,
          "not a drivecal run log");
    }
    if (!hdf5::has_attribute(root, detail::kAttrFormatVersion, where)) {
      throw InputError("attribute format_version missing", where);
    }
    log_.format_version = hdf5::read_integer_attribute(root, detail::kAttrFormatVersion, where);
    if (log_.format_version != detail::kFormatVersion) {
      throw InputError("format_version " + std::to_string(log_.format_version) +
                           " is not supported (this drivecal reads version " +
                           std::to_string(detail::kFormatVersion) + ")",
                       where,
                       log_.format_version > detail::kFormatVersion ? "update drivecal" : "");
    }
    RunHeader& h = log_.header;
    h.tool_version = string_attribute(root, detail::kAttrToolVersion, where, true);
    h.start_time_utc = string_attribute(root, detail::kAttrStartTime, where, true);
    h.machine = string_attribute(root, detail::kAttrMachine, where, false);
    h.profile_path = string_attribute(root, detail::kAttrProfilePath, where, false);
    h.profile_sha256 = string_attribute(root, detail::kAttrProfileSha, where, false);
    h.process_path = string_attribute(root, detail::kAttrProcessPath, where, false);
    h.process_sha256 = string_attribute(root, detail::kAttrProcessSha, where, false);
    log_.end_time_utc = string_attribute(root, detail::kAttrEndTime, where, false);
    log_.stop_reason = string_attribute(root, detail::kAttrStopReason, where, false);
    if (hdf5::has_attribute(root, detail::kAttrComplete, where)) {
      const std::int64_t complete =
          hdf5::read_integer_attribute(root, detail::kAttrComplete, where);
      if (complete != 0 && complete != 1) {
        throw InputError("attribute complete = " + std::to_string(complete) + " is not 0 or 1",
                         where);
      }
      log_.complete = complete == 1;
    }
    // Further string attributes: the header's free ones (written at open) and those of the
    // end; the file does not say which is which, so they are all header attributes.
    for (const std::string& name : hdf5::attribute_names(root, where)) {
      if (detail::is_reserved_root_attribute(name)) continue;
      if (is_string_attribute(root, name, where)) {
        h.attributes.emplace_back(name, hdf5::read_string_attribute(root, name, where, heap_));
      }
    }
  }

  Found inspect(hid_t group, const std::string& name, const std::string& where) {
    Found f;
    f.name = name;
    f.where = where;
    f.dataset = hdf5::dataset_handle(H5Dopen2(group, name.c_str(), H5P_DEFAULT));
    if (!f.dataset) {
      throw InputError("cannot open the dataset (" + hdf5::last_hdf5_error() + ")", where);
    }
    f.type = hdf5::type_handle(H5Dget_type(f.dataset.get()));
    Handle space = hdf5::space_handle(H5Dget_space(f.dataset.get()));
    if (!f.type || !space) {
      throw InputError("type or shape unreadable (" + hdf5::last_hdf5_error() + ")", where);
    }
    const H5T_class_t type_class = H5Tget_class(f.type.get());
    if (type_class == H5T_STRING) {
      f.text = true;
    } else if (type_class != H5T_FLOAT || H5Tget_size(f.type.get()) != 8) {
      throw InputError(
          "expected float64 values or strings, found " + hdf5::describe_type(f.type.get()), where);
    }
    const H5S_class_t space_class = H5Sget_simple_extent_type(space.get());
    if (space_class != H5S_SIMPLE || H5Sget_simple_extent_ndims(space.get()) != 1) {
      throw InputError("expected a one-dimensional dataset", where);
    }
    hsize_t length = 0;
    if (H5Sget_simple_extent_dims(space.get(), &length, nullptr) < 0) {
      throw InputError("shape unreadable (" + hdf5::last_hdf5_error() + ")", where);
    }
    if (length > options_.max_rows) {
      throw InputError(std::to_string(length) + " rows, more than the " +
                           std::to_string(options_.max_rows) + " accepted",
                       where);
    }
    f.length = static_cast<std::size_t>(length);
    if (!f.text) {
      if (!hdf5::has_attribute(f.dataset.get(), detail::kAttrUnit, where)) {
        throw InputError("unit attribute missing", where,
                         "every numeric dataset of a run log has a string attribute unit");
      }
      f.unit = hdf5::read_string_attribute(f.dataset.get(), detail::kAttrUnit, where, heap_);
    }
    return f;
  }

  std::vector<double> read_numbers(const Found& f, std::size_t rows) {
    std::vector<double> values(f.length);
    if (f.length > 0 && H5Dread(f.dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT,
                                values.data()) < 0) {
      throw InputError("cannot read the values (" + hdf5::last_hdf5_error() + ")", f.where);
    }
    values.resize(rows);
    return values;
  }

  std::vector<std::string> read_texts(const Found& f, std::size_t rows) {
    std::vector<std::string> out;
    out.reserve(rows);
    if (f.length == 0) return out;
    const htri_t variable = H5Tis_variable_str(f.type.get());
    if (variable < 0) {
      throw InputError("string type unreadable (" + hdf5::last_hdf5_error() + ")", f.where);
    }
    if (variable > 0) {
      heap_.require_intact(f.where);
      Handle memory = hdf5::type_handle(H5Tcopy(H5T_C_S1));
      if (!memory || H5Tset_size(memory.get(), H5T_VARIABLE) < 0) {
        throw InputError("cannot make a string type (" + hdf5::last_hdf5_error() + ")", f.where);
      }
      std::vector<char*> pointers(f.length, nullptr);
      if (H5Dread(f.dataset.get(), memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, pointers.data()) <
          0) {
        throw InputError("cannot read the strings (" + hdf5::last_hdf5_error() + ")", f.where);
      }
      for (std::size_t i = 0; i < rows; ++i) out.emplace_back(pointers[i] ? pointers[i] : "");
      Handle space = hdf5::space_handle(H5Dget_space(f.dataset.get()));
      if (space) (void)H5Dvlen_reclaim(memory.get(), space.get(), H5P_DEFAULT, pointers.data());
      return out;
    }
    const std::size_t size = H5Tget_size(f.type.get());
    if (size == 0 || size > kMaxTextBytes + 1) {
      throw InputError("strings of " + std::to_string(size) + " bytes; at most " +
                           std::to_string(kMaxTextBytes + 1) + " accepted",
                       f.where);
    }
    Handle memory = hdf5::type_handle(H5Tcopy(f.type.get()));
    if (!memory) {
      throw InputError("cannot copy the string type (" + hdf5::last_hdf5_error() + ")", f.where);
    }
    const bool space_padded = H5Tget_strpad(f.type.get()) == H5T_STR_SPACEPAD;
    std::vector<char> bytes(f.length * size);
    if (H5Dread(f.dataset.get(), memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()) < 0) {
      throw InputError("cannot read the strings (" + hdf5::last_hdf5_error() + ")", f.where);
    }
    for (std::size_t i = 0; i < rows; ++i) {
      const char* p = bytes.data() + i * size;
      std::size_t n = 0;
      while (n < size && p[n] != '\0') ++n;
      std::string s(p, n);
      if (space_padded) {
        while (!s.empty() && s.back() == ' ') s.pop_back();
      }
      out.push_back(std::move(s));
    }
    return out;
  }

  TableData read_table(const std::string& name, const std::string& where, bool& had_rows) {
    TableData t;
    t.name = name;
    if (!is_valid_name(name)) {
      throw InputError("table name is not 1 to 64 letters, digits or '_'", where);
    }
    Handle group = hdf5::group_handle(H5Gopen2(file_, name.c_str(), H5P_DEFAULT));
    if (!group) throw InputError("cannot open the group (" + hdf5::last_hdf5_error() + ")", where);
    const hid_t g = group.get();
    require_compact_links(g, where);
    if (!hdf5::has_attribute(g, detail::kAttrRate, where)) {
      throw InputError("attribute rate_hz missing", where, "0 marks an irregular table");
    }
    t.rate_hz = hdf5::read_number_attribute(g, detail::kAttrRate, where);
    if (!std::isfinite(t.rate_hz) || t.rate_hz < 0.0) {
      throw InputError("rate_hz = " + number_text(t.rate_hz) + " is negative or not finite", where);
    }
    std::optional<std::size_t> rows;
    if (hdf5::has_attribute(g, detail::kAttrRows, where)) {
      const std::int64_t r = hdf5::read_integer_attribute(g, detail::kAttrRows, where);
      if (r < 0) throw InputError("rows = " + std::to_string(r) + " is negative", where);
      rows = static_cast<std::size_t>(r);
    }
    had_rows = rows.has_value();
    if (hdf5::has_attribute(g, detail::kAttrDropped, where)) {
      const std::int64_t d = hdf5::read_integer_attribute(g, detail::kAttrDropped, where);
      if (d < 0) throw InputError("dropped_rows = " + std::to_string(d) + " is negative", where);
      t.dropped_rows = static_cast<std::uint64_t>(d);
      if (d > 0) {
        log_.warnings.push_back(where + ": the writer dropped " + std::to_string(d) +
                                " rows (its ring overflowed)");
      }
    }
    for (const std::string& a : hdf5::attribute_names(g, where)) {
      if (a == detail::kAttrRate || a == detail::kAttrRows || a == detail::kAttrDropped) continue;
      if (is_string_attribute(g, a, where)) {
        t.attributes.emplace_back(a, hdf5::read_string_attribute(g, a, where, heap_));
      }
    }

    std::vector<Found> found;
    const auto links = hdf5::list_links(g, where, kMaxColumns + 1);
    if (links.size() > kMaxColumns) {
      throw InputError("more than " + std::to_string(kMaxColumns) + " datasets", where);
    }
    for (const hdf5::LinkEntry& link : links) {
      const std::string dataset_where = where + "/" + link.name;
      require_hard_link(link, dataset_where);
      if (hdf5::object_type(g, link.name) != H5O_TYPE_DATASET) {
        throw InputError("expected a dataset (a column), found another object", dataset_where);
      }
      found.push_back(inspect(g, link.name, dataset_where));
    }
    if (found.empty()) throw InputError("no dataset", where, "a table has at least one column");

    // Lengths: all equal (= rows) in a finished file; a killed writer may leave them differing
    // by the rows of the flush it was in.
    std::size_t common = found[0].length;
    std::size_t longest = found[0].length;
    for (const Found& f : found) {
      common = std::min(common, f.length);
      longest = std::max(longest, f.length);
    }
    if (rows) {
      for (const Found& f : found) {
        if (f.length != *rows) {
          throw InputError(std::to_string(f.length) + " rows, the table's rows attribute says " +
                               std::to_string(*rows),
                           f.where);
        }
      }
    } else if (longest != common) {
      log_.warnings.push_back(where + ": datasets of " + std::to_string(common) + " to " +
                              std::to_string(longest) + " rows (writer killed during a flush); " +
                              std::to_string(common) + " rows kept");
    }
    std::size_t bytes = 0;
    for (const Found& f : found) bytes += f.length * (f.text ? 64 : 8);
    value_bytes_ += bytes;
    if (value_bytes_ > options_.max_value_bytes) {
      throw InputError("more than " + std::to_string(options_.max_value_bytes) + " bytes of values",
                       log_.source);
    }

    for (const Found& f : found) {
      if (f.text) {
        t.text_columns.push_back({f.name, read_texts(f, common)});
      } else {
        const std::string_view standard = standard_unit(name, f.name);
        if (!standard.empty() && f.unit != standard) {
          throw InputError("unit '" + f.unit + "', expected '" + std::string(standard) + "'",
                           f.where);
        }
        t.columns.push_back({f.name, f.unit, read_numbers(f, common)});
      }
    }
    std::size_t n = common;
    if (!rows) n = trim_unwritten(t, n, where);
    t.rows = n;
    for (ColumnData& c : t.columns) c.values.resize(n);
    for (TextColumnData& c : t.text_columns) c.values.resize(n);
    check_time(t, where);
    return t;
  }

  // Rows at the end of an unfinished table whose numbers are all NaN (the fill value) were
  // extended but never written.
  std::size_t trim_unwritten(const TableData& t, std::size_t n, const std::string& where) {
    if (t.columns.empty()) return n;
    const std::size_t before = n;
    while (n > 0) {
      bool all_nan = true;
      for (const ColumnData& c : t.columns) all_nan = all_nan && std::isnan(c.values[n - 1]);
      if (!all_nan) break;
      --n;
    }
    if (n != before) {
      log_.warnings.push_back(where + ": " + std::to_string(before - n) +
                              " trailing rows never written (dropped)");
    }
    return n;
  }

  void check_time(const TableData& t, const std::string& where) {
    if (!t.has("time")) return;
    const std::vector<double>& time = t.values("time");
    const std::string time_where = where + "/time";
    for (std::size_t i = 0; i < time.size(); ++i) {
      if (!std::isfinite(time[i])) {
        throw InputError("row " + std::to_string(i) + ": time is not finite", time_where);
      }
      // Irregular tables (rate 0: events, blocks) keep the push order of several producers
      // (docs/run-log-format.md, "Reading"); only sampled tables must be in time order.
      if (t.rate_hz > 0.0 && i > 0 && time[i] < time[i - 1]) {
        throw InputError("row " + std::to_string(i) + ": time decreases (" + number_text(time[i]) +
                             " after " + number_text(time[i - 1]) + ")",
                         time_where);
      }
    }
  }

  hid_t file_;
  const ReadOptions& options_;
  const hdf5::GlobalHeapGuard& heap_;
  RunLog log_;
  std::size_t value_bytes_ = 0;
};

RunLog validate(const Handle& file, const std::string& source, const ReadOptions& options,
                const hdf5::GlobalHeapGuard& heap, std::vector<std::string> warnings) {
  return Validator(file.get(), source, options, heap, std::move(warnings)).run();
}

}  // namespace

RunLog read_run_log(const std::filesystem::path& path, const ReadOptions& options) {
  hdf5::ErrorSilencer silence;
  const std::string source = path.string();
  hdf5::require_hdf5_file(path,
                          "a run log is an HDF5 file written by drivecal-monitor; this one is "
                          "damaged or of another kind");
  const auto heap = hdf5::GlobalHeapGuard::for_file(path);
  Handle file = hdf5::file_handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  if (file) return validate(file, source, options, heap, {});
  const std::string reason = hdf5::last_hdf5_error();

  // A file being written (SWMR), or whose writer was killed while writing.
  file = hdf5::file_handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, H5P_DEFAULT));
  if (file) {
    return validate(file, source, options, heap,
                    {source + ": opened in SWMR read mode: the file is being written, or its "
                              "writer was killed; the tables end at its last flush"});
  }

  // Marked "open for writing" outside SWMR mode (a writer killed within the milliseconds of
  // opening or closing): read an in-memory copy with the mark cleared; the file is not touched.
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > 0 && size <= options.max_image_bytes) {
    std::vector<std::byte> image(size);
    std::ifstream in(path, std::ios::binary);
    if (in.read(reinterpret_cast<char*>(image.data()), static_cast<std::streamsize>(size))) {
      file = open_image(image, true);
      if (file) {
        const auto image_heap = hdf5::GlobalHeapGuard::for_image(image);
        return validate(file, source, options, image_heap,
                        {source + ": marked as still open for writing (its writer was killed); "
                                  "read from an in-memory copy with the mark cleared"});
      }
    }
  }
  throw InputError("cannot be opened as HDF5 (" + reason + ")", source,
                   "the file may be truncated or damaged");
}

RunLog read_run_log_image(std::span<const std::byte> image, const std::string& source_name,
                          const ReadOptions& options) {
  hdf5::ErrorSilencer silence;
  constexpr std::size_t kSignatureBytes = 8;
  if (image.size() < kSignatureBytes) {
    throw InputError("is not an HDF5 file image (" + std::to_string(image.size()) + " bytes)",
                     source_name);
  }
  const auto heap = hdf5::GlobalHeapGuard::for_image(image);
  Handle file = open_image(image, false);
  if (file) return validate(file, source_name, options, heap, {});
  const std::string reason = hdf5::last_hdf5_error();
  file = open_image(image, true);
  if (file) {
    return validate(file, source_name, options, heap,
                    {source_name + ": marked as still open for writing (its writer was killed); "
                                   "read with the mark cleared"});
  }
  throw InputError("cannot be opened as HDF5 (" + reason + ")", source_name,
                   "the file may be truncated or damaged");
}

}  // namespace drivecal::runlog
