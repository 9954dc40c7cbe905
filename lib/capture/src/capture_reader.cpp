#include "drivecal/capture/capture_reader.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <system_error>

#include "drivecal/capture/format.hpp"
#include "drivecal/core/error.hpp"
#include "hdf5_support.hpp"

namespace drivecal::capture {

const Dataset& Run::dataset(std::string_view dataset_name) const {
  const auto it = datasets.find(dataset_name);
  if (it == datasets.end()) {
    throw InputError("dataset '" + std::string(dataset_name) + "' missing",
                     std::string(kRunsGroup) + "/" + name);
  }
  return it->second;
}

const Run* Capture::find_run(std::string_view name) const noexcept {
  for (const Run& r : runs) {
    if (r.name == name) return &r;
  }
  return nullptr;
}

const Run& Capture::run(std::string_view name) const {
  if (const Run* r = find_run(name)) return *r;
  throw InputError("run '" + std::string(name) + "' missing",
                   source + ": " + std::string(kRunsGroup));
}

namespace {

using detail::Handle;

// Private HDF5 1.10 file-access property that clears the superblock's "open for writing"
// flags on open (what h5clear -s uses). Only ever set on in-memory copies here.
constexpr const char* kClearStatusFlagsProperty = "clear_status_flags";
// Growth step of the in-memory (core) driver, bytes.
constexpr std::size_t kCoreIncrementBytes = 1 << 16;

std::atomic<unsigned long> image_counter{0};

Handle open_image(std::span<const std::byte> image, bool clear_status_flags) {
  Handle fapl = detail::plist_handle(H5Pcreate(H5P_FILE_ACCESS));
  if (!fapl || H5Pset_fapl_core(fapl.get(), kCoreIncrementBytes, 0) < 0 ||
      H5Pset_file_image(fapl.get(), const_cast<std::byte*>(image.data()), image.size()) < 0) {
    return {};
  }
  if (clear_status_flags) {
    hbool_t clear = 1;
    if (H5Pset(fapl.get(), kClearStatusFlagsProperty, &clear) < 0) return {};
  }
  // The core driver identifies open files by name; give every image its own.
  const std::string name = "drivecal-capture-image-" + std::to_string(image_counter.fetch_add(1));
  return detail::file_handle(
      H5Fopen(name.c_str(), clear_status_flags ? H5F_ACC_RDWR : H5F_ACC_RDONLY, fapl.get()));
}

void require_hard_link(const detail::LinkEntry& link, const std::string& where) {
  if (link.type != H5L_TYPE_HARD) {
    throw InputError(link.type == H5L_TYPE_SOFT       ? "is a soft link"
                     : link.type == H5L_TYPE_EXTERNAL ? "is an external link"
                                                      : "is not a hard link",
                     where, "a capture holds its groups and datasets directly");
  }
}

Handle open_group(hid_t parent, const std::string& name, const std::string& where) {
  if (detail::object_type(parent, name) != H5O_TYPE_GROUP) {
    throw InputError("expected a group", where);
  }
  Handle group = detail::group_handle(H5Gopen2(parent, name.c_str(), H5P_DEFAULT));
  if (!group) throw InputError("cannot open the group (" + detail::last_hdf5_error() + ")", where);
  return group;
}

std::string number_text(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.10g", value);
  return buffer;
}

struct DatasetInfo {
  std::string name;
  Handle dataset;
  std::string unit;
  std::size_t length = 0;
};

DatasetInfo inspect_dataset(hid_t run, const std::string& name, const std::string& where,
                            const detail::GlobalHeapGuard& heap) {
  DatasetInfo info;
  info.name = name;
  info.dataset = detail::dataset_handle(H5Dopen2(run, name.c_str(), H5P_DEFAULT));
  if (!info.dataset) {
    throw InputError("cannot open the dataset (" + detail::last_hdf5_error() + ")", where);
  }
  Handle type = detail::type_handle(H5Dget_type(info.dataset.get()));
  Handle space = detail::space_handle(H5Dget_space(info.dataset.get()));
  if (!type || !space) {
    throw InputError("type or shape unreadable (" + detail::last_hdf5_error() + ")", where);
  }
  if (H5Tget_class(type.get()) != H5T_FLOAT || H5Tget_size(type.get()) != 8) {
    throw InputError("expected float64 values, found " + detail::describe_type(type.get()), where);
  }
  const H5S_class_t space_class = H5Sget_simple_extent_type(space.get());
  if (space_class == H5S_SCALAR) {
    throw InputError("expected a one-dimensional dataset, found a scalar", where);
  }
  if (space_class == H5S_NULL) {
    throw InputError("expected a one-dimensional dataset, found an empty (null) one", where);
  }
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) throw InputError("shape unreadable (" + detail::last_hdf5_error() + ")", where);
  if (rank != 1) {
    throw InputError(
        "expected a one-dimensional dataset, found " + std::to_string(rank) + " dimensions", where);
  }
  hsize_t length = 0;
  if (H5Sget_simple_extent_dims(space.get(), &length, nullptr) != 1) {
    throw InputError("shape unreadable (" + detail::last_hdf5_error() + ")", where);
  }
  if (length > std::numeric_limits<std::size_t>::max() / sizeof(double)) {
    throw InputError("claims " + std::to_string(length) + " values", where);
  }
  info.length = static_cast<std::size_t>(length);
  info.unit = detail::read_string_attribute(info.dataset.get(), "unit", where, heap);
  if (const auto unit = standard_unit(name); unit && *unit != info.unit) {
    throw InputError("unit is '" + info.unit + "', the format fixes '" + std::string(*unit) + "'",
                     where);
  }
  return info;
}

std::vector<double> read_values(const DatasetInfo& info, std::size_t rows,
                                const std::string& where) {
  std::vector<double> values(rows);
  if (rows == 0) return values;
  hsize_t start = 0;
  hsize_t count = rows;
  Handle file_space = detail::space_handle(H5Dget_space(info.dataset.get()));
  Handle memory_space = detail::space_handle(H5Screate_simple(1, &count, nullptr));
  if (!file_space || !memory_space ||
      H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, &start, nullptr, &count, nullptr) < 0 ||
      H5Dread(info.dataset.get(), H5T_NATIVE_DOUBLE, memory_space.get(), file_space.get(),
              H5P_DEFAULT, values.data()) < 0) {
    throw InputError("values cannot be read (" + detail::last_hdf5_error() + ")", where);
  }
  return values;
}

class Validator {
 public:
  Validator(hid_t file, std::string source, const ReadOptions& options,
            const detail::GlobalHeapGuard& heap)
      : file_(file), options_(options), heap_(heap) {
    capture_.source = std::move(source);
  }

  Capture run() && {
    read_root();
    read_axes();
    read_runs();
    return std::move(capture_);
  }

  std::vector<std::string>& warnings() { return capture_.warnings; }

 private:
  std::string where(std::string_view object_path) const {
    return capture_.source + ": " + std::string(object_path);
  }

  void read_root() {
    const std::string root = where("/");
    if (!detail::has_attribute(file_, "format", root)) {
      throw InputError("format attribute missing", root,
                       "not a drivecal capture; captures are written by `drivecal capture`");
    }
    const std::string format = detail::read_string_attribute(file_, "format", root, heap_);
    if (format != kFormatName) {
      throw InputError("format is '" + format + "', expected '" + std::string(kFormatName) + "'",
                       root, "not a drivecal capture");
    }
    const std::int64_t version = detail::read_integer_attribute(file_, "format_version", root);
    if (version > kFormatVersion) {
      throw InputError("format_version " + std::to_string(version) +
                           " is newer than this drivecal reads (" + std::to_string(kFormatVersion) +
                           ")",
                       root, "update drivecal");
    }
    if (version != kFormatVersion) {
      throw InputError("format_version " + std::to_string(version) + " unknown", root,
                       "format version 1 is the first");
    }
    if (detail::has_attribute(file_, "machine", root)) {
      capture_.machine = detail::read_string_attribute(file_, "machine", root, heap_);
    }
  }

  void read_axes() {
    if (!detail::has_link(file_, "machine")) return;
    Handle machine = open_group(file_, "machine", where("/machine"));
    if (!detail::has_link(machine.get(), "axes")) return;
    const std::string axes_path(kAxesGroup);
    Handle axes = open_group(machine.get(), "axes", where(axes_path));
    for (const detail::LinkEntry& link : detail::list_links(axes.get(), where(axes_path))) {
      const std::string axis_where = where(axes_path + "/" + link.name);
      require_hard_link(link, axis_where);
      Handle axis = open_group(axes.get(), link.name, axis_where);
      AxisParameters p;
      p.torque_constant_Nm_per_A =
          detail::read_number_attribute(axis.get(), "torque_constant_Nm_per_A", axis_where);
      p.screw_lead_mm = detail::read_number_attribute(axis.get(), "screw_lead_mm", axis_where);
      p.efficiency = detail::read_number_attribute(axis.get(), "efficiency", axis_where);
      check_axis(p, axis_where);
      capture_.axes[link.name] = p;
    }
  }

  static void check_axis(const AxisParameters& p, const std::string& where) {
    if (!(p.torque_constant_Nm_per_A > 0.0) || !std::isfinite(p.torque_constant_Nm_per_A)) {
      throw InputError("torque_constant_Nm_per_A " + number_text(p.torque_constant_Nm_per_A) +
                           " must be a finite value > 0",
                       where);
    }
    if (!(p.screw_lead_mm > 0.0) || !std::isfinite(p.screw_lead_mm)) {
      throw InputError(
          "screw_lead_mm " + number_text(p.screw_lead_mm) + " must be a finite value > 0", where);
    }
    if (!(p.efficiency > 0.0 && p.efficiency <= 1.0)) {
      throw InputError("efficiency " + number_text(p.efficiency) + " must lie in (0, 1]", where);
    }
  }

  void read_runs() {
    if (!detail::has_link(file_, "runs")) return;
    const std::string runs_path(kRunsGroup);
    Handle runs = open_group(file_, "runs", where(runs_path));
    for (const detail::LinkEntry& link : detail::list_links(runs.get(), where(runs_path))) {
      const std::string run_path = runs_path + "/" + link.name;
      require_hard_link(link, where(run_path));
      Handle group = open_group(runs.get(), link.name, where(run_path));
      capture_.runs.push_back(read_run(group.get(), link.name, run_path));
    }
  }

  Run read_run(hid_t group, const std::string& name, const std::string& run_path) {
    const std::string w = where(run_path);
    Run run;
    run.name = name;
    run.kind = parse_run_kind(detail::read_string_attribute(group, kAttrKind, w, heap_), w);
    if (kind_needs_axis(run.kind) || detail::has_attribute(group, kAttrAxis, w)) {
      run.axis = detail::read_string_attribute(group, kAttrAxis, w, heap_);
    }
    if (kind_needs_axis(run.kind) && capture_.axes.count(run.axis) == 0) {
      throw InputError(
          "axis '" + run.axis + "' has no group " + std::string(kAxesGroup) + "/" + run.axis, w,
          "a capture gives K_t, screw lead and efficiency of every axis it moves");
    }
    run.sample_rate_hz = detail::read_number_attribute(group, kAttrSampleRate, w);
    if (!(run.sample_rate_hz > 0.0) || !std::isfinite(run.sample_rate_hz)) {
      throw InputError(
          "sample_rate_hz " + number_text(run.sample_rate_hz) + " must be a finite value > 0", w);
    }
    const bool has_complete = detail::has_attribute(group, kAttrComplete, w);
    if (has_complete) {
      const std::int64_t complete = detail::read_integer_attribute(group, kAttrComplete, w);
      if (complete != 0 && complete != 1) {
        throw InputError("complete is " + std::to_string(complete) + ", expected 0 or 1", w);
      }
      run.complete = complete == 1;
    }
    std::optional<std::int64_t> samples;
    if (detail::has_attribute(group, kAttrSamples, w)) {
      samples = detail::read_integer_attribute(group, kAttrSamples, w);
      if (*samples < 0) throw InputError("samples is " + std::to_string(*samples), w);
    }
    if (detail::has_attribute(group, kAttrStopReason, w)) {
      run.stop_reason = detail::read_string_attribute(group, kAttrStopReason, w, heap_);
    }
    run.finished = samples.has_value() || !has_complete || run.complete;
    for (const std::string& attribute : detail::attribute_names(group, w)) {
      if (auto value = detail::read_attribute_value(group, attribute, heap_)) {
        run.attributes.emplace(attribute, std::move(*value));
      }
    }

    std::vector<DatasetInfo> datasets;
    for (const detail::LinkEntry& link : detail::list_links(group, w)) {
      const std::string dataset_where = where(run_path + "/" + link.name);
      require_hard_link(link, dataset_where);
      // Groups and named types inside a run are extensions; only datasets are checked.
      if (detail::object_type(group, link.name) != H5O_TYPE_DATASET) continue;
      datasets.push_back(inspect_dataset(group, link.name, dataset_where, heap_));
    }
    const auto required = required_datasets(run.kind);
    for (const std::string_view r : required) {
      const bool present = std::any_of(datasets.begin(), datasets.end(),
                                       [&](const DatasetInfo& d) { return d.name == r; });
      if (!present) {
        std::string list;
        for (const std::string_view q : required)
          list += (list.empty() ? "" : ", ") + std::string(q);
        throw InputError("dataset '" + std::string(r) + "' missing", w,
                         "a " + std::string(to_string(run.kind)) + " run records " + list);
      }
    }

    std::size_t shortest = std::numeric_limits<std::size_t>::max();
    std::size_t longest = 0;
    for (const DatasetInfo& d : datasets) {
      shortest = std::min(shortest, d.length);
      longest = std::max(longest, d.length);
    }
    if (datasets.empty()) shortest = 0;
    if (shortest != longest) {
      if (run.finished) {
        std::string lengths;
        for (const DatasetInfo& d : datasets) {
          lengths += (lengths.empty() ? "" : ", ") + d.name + " " + std::to_string(d.length);
        }
        throw InputError("datasets differ in length (" + lengths + ")", w,
                         "every dataset of a run holds one value per sample");
      }
    }
    if (samples && run.finished && static_cast<std::size_t>(*samples) != shortest) {
      throw InputError("samples is " + std::to_string(*samples) + " but the datasets hold " +
                           std::to_string(shortest) + " values",
                       w);
    }
    const std::size_t bytes = shortest * sizeof(double) * datasets.size();
    if (bytes > options_.max_value_bytes || value_bytes_ > options_.max_value_bytes - bytes) {
      throw InputError("holds more values than ReadOptions::max_value_bytes (" +
                           std::to_string(options_.max_value_bytes) + " bytes) allows",
                       w);
    }
    value_bytes_ += bytes;

    std::vector<std::vector<double>> values;
    values.reserve(datasets.size());
    for (const DatasetInfo& d : datasets) {
      values.push_back(read_values(d, shortest, where(run_path + "/" + d.name)));
    }
    std::size_t rows = shortest;
    if (!run.finished) {
      // Rows at the end where every dataset holds the fill value NaN were extended but never
      // written before the writer stopped.
      while (rows > 0 && std::all_of(values.begin(), values.end(),
                                     [&](const auto& v) { return std::isnan(v[rows - 1]); })) {
        --rows;
      }
      run.dropped_rows = longest - rows;
      for (auto& v : values) v.resize(rows);
      std::string note = w + ": not finished by its writer (complete = 0, no samples attribute); " +
                         std::to_string(rows) + " samples read";
      if (run.dropped_rows > 0) {
        note += ", " + std::to_string(run.dropped_rows) +
                " incomplete rows at the end dropped (datasets cut to the common length)";
      }
      capture_.warnings.push_back(std::move(note));
    }
    run.samples = rows;
    for (std::size_t j = 0; j < datasets.size(); ++j) {
      run.datasets.emplace(datasets[j].name, Dataset{datasets[j].unit, std::move(values[j])});
    }
    return run;
  }

  hid_t file_;
  const ReadOptions& options_;
  const detail::GlobalHeapGuard& heap_;
  Capture capture_;
  std::size_t value_bytes_ = 0;
};

Capture validate(const Handle& file, const std::string& source, const ReadOptions& options,
                 const detail::GlobalHeapGuard& heap, std::vector<std::string> warnings) {
  Validator validator(file.get(), source, options, heap);
  validator.warnings() = std::move(warnings);
  return std::move(validator).run();
}

}  // namespace

Capture CaptureReader::read(const std::filesystem::path& path) const {
  detail::ErrorSilencer silence;
  const std::string source = path.string();
  detail::require_hdf5_file(path,
                            "a capture is an HDF5 file written by `drivecal capture`; this one is "
                            "damaged or of another kind");

  std::vector<std::string> warnings;
  const auto heap = detail::GlobalHeapGuard::for_file(path);
  Handle file = detail::file_handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  if (file) return validate(file, source, options_, heap, {});
  const std::string reason = detail::last_hdf5_error();

  // A file being written in SWMR mode, or whose SWMR writer was killed.
  file =
      detail::file_handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, H5P_DEFAULT));
  if (file) {
    warnings.push_back(source +
                       ": opened in SWMR read mode: the file is being written, or its writer "
                       "was killed; runs with complete = 0 end at the writer's last flush");
    return validate(file, source, options_, heap, std::move(warnings));
  }

  // A file left marked "open for writing" by a writer killed outside SWMR mode: read a copy
  // in memory with the mark cleared (the file itself is not touched).
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > 0 && size <= options_.max_image_bytes) {
    std::vector<std::byte> image(size);
    std::ifstream in(path, std::ios::binary);
    if (in.read(reinterpret_cast<char*>(image.data()), static_cast<std::streamsize>(size))) {
      file = open_image(image, true);
      if (file) {
        const auto image_heap = detail::GlobalHeapGuard::for_image(image);
        warnings.push_back(source +
                           ": marked as still open for writing (its writer was killed or "
                           "crashed); read from an in-memory copy with the mark cleared "
                           "(CaptureWriter::open() or `h5clear -s` repairs the file)");
        return validate(file, source, options_, image_heap, std::move(warnings));
      }
    }
  }
  throw InputError("cannot be opened as HDF5 (" + reason + ")", source,
                   "the file may be truncated or damaged");
}

Capture CaptureReader::read_image(std::span<const std::byte> image,
                                  const std::string& source_name) const {
  detail::ErrorSilencer silence;
  constexpr std::size_t kSignatureBytes = 8;
  if (image.size() < kSignatureBytes) {
    throw InputError("is not an HDF5 file image (" + std::to_string(image.size()) + " bytes)",
                     source_name);
  }
  const auto heap = detail::GlobalHeapGuard::for_image(image);
  Handle file = open_image(image, false);
  if (file) return validate(file, source_name, options_, heap, {});
  const std::string reason = detail::last_hdf5_error();
  file = open_image(image, true);
  if (file) {
    return validate(file, source_name, options_, heap,
                    {source_name + ": marked as still open for writing (its writer was killed "
                                   "or crashed); read with the mark cleared"});
  }
  throw InputError("cannot be opened as HDF5 (" + reason + ")", source_name,
                   "the file may be truncated or damaged");
}

Capture read_capture(const std::filesystem::path& path, const ReadOptions& options) {
  return CaptureReader(options).read(path);
}

Capture read_capture_image(std::span<const std::byte> image, const std::string& source_name,
                           const ReadOptions& options) {
  return CaptureReader(options).read_image(image, source_name);
}

}  // namespace drivecal::capture
