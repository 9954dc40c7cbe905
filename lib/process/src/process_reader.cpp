#include "drivecal/process/process_reader.hpp"

#include <atomic>
#include <cerrno>
#include <climits>
#include <cstring>
#include <fstream>
#include <limits>
#include <system_error>

#include "checks.hpp"
#include "drivecal/core/error.hpp"
#include "drivecal/process/format.hpp"
#include "hdf5_support.hpp"
#include "layout.hpp"
#include "table_io.hpp"

namespace drivecal::process {
namespace {

using detail::Handle;

constexpr std::size_t kCoreIncrementBytes = 1 << 16;
std::atomic<unsigned long> image_counter{0};

Handle open_image(std::span<const std::byte> image) {
  Handle fapl = detail::plist_handle(H5Pcreate(H5P_FILE_ACCESS));
  if (!fapl || H5Pset_fapl_core(fapl.get(), kCoreIncrementBytes, 0) < 0 ||
      H5Pset_file_image(fapl.get(), const_cast<std::byte*>(image.data()), image.size()) < 0) {
    return {};
  }
  // The core driver identifies open files by name; give every image its own.
  const std::string name = "drivecal-process-image-" + std::to_string(image_counter.fetch_add(1));
  return detail::file_handle(H5Fopen(name.c_str(), H5F_ACC_RDONLY, fapl.get()));
}

int to_int(std::int64_t value, const std::string& name, const std::string& where) {
  if (value < INT_MIN || value > INT_MAX) {
    throw InputError(name + " is " + std::to_string(value) + ", out of range", where);
  }
  return static_cast<int>(value);
}

class Reader {
 public:
  Reader(hid_t file, std::string source, const ReadOptions& options,
         const detail::GlobalHeapGuard& heap)
      : file_(file), source_(std::move(source)), options_(options), heap_(heap) {}

  ProcessData read() && {
    read_root();
    read_program();
    read_tool();
    read_material();
    read_stock();
    read_simulation();
    data_.header.validate(source_);
    read_blocks();
    read_states();
    data_.validate(source_);
    return std::move(data_);
  }

 private:
  std::string where(const std::string& object) const { return source_ + ": " + object; }

  std::string text(hid_t obj, const char* name, const std::string& w) const {
    return detail::read_string_attribute(obj, name, w, heap_);
  }
  std::string optional_text(hid_t obj, const char* name, const std::string& w) const {
    return detail::has_attribute(obj, name, w) ? text(obj, name, w) : std::string();
  }
  static double number(hid_t obj, const char* name, const std::string& w) {
    const double value = detail::read_number_attribute(obj, name, w);
    detail::require_finite(value, name, w);
    return value;
  }
  static int integer(hid_t obj, const char* name, const std::string& w) {
    return to_int(detail::read_integer_attribute(obj, name, w), name, w);
  }

  void read_root() {
    const std::string w = where("/");
    if (!detail::has_attribute(file_, "format", w)) {
      throw InputError("format attribute missing", w,
                       "not a drivecal process file; they are written by `drivecal virtual`");
    }
    const std::string format = text(file_, "format", w);
    if (format != kFormatName) {
      throw InputError("format is '" + format + "', expected '" + std::string(kFormatName) + "'", w,
                       "not a drivecal process file");
    }
    const std::int64_t version = detail::read_integer_attribute(file_, "format_version", w);
    if (version > kFormatVersion) {
      throw InputError("format_version " + std::to_string(version) +
                           " is newer than this drivecal reads (" + std::to_string(kFormatVersion) +
                           ")",
                       w, "update drivecal");
    }
    if (version != kFormatVersion) {
      throw InputError("format_version " + std::to_string(version) + " unknown", w,
                       "format version 1 is the first");
    }
    ProcessHeader& h = data_.header;
    h.creator = text(file_, "creator", w);
    h.creator_version = text(file_, "creator_version", w);
    h.created_utc = text(file_, "created_utc", w);
  }

  void read_program() {
    const std::string w = where("/program");
    ProcessHeader& h = data_.header;
    h.program_text = detail::read_string_dataset(file_, detail::kProgramDataset,
                                                 options_.max_program_bytes, w, heap_);
    Handle program = detail::dataset_handle(H5Dopen2(file_, detail::kProgramDataset, H5P_DEFAULT));
    if (!program) throw InputError("cannot open (" + detail::last_hdf5_error() + ")", w);
    h.program_name = text(program.get(), "name", w);
    h.program_sha256 = text(program.get(), "sha256", w);
  }

  void read_tool() {
    const std::string w = where("/tool");
    Handle group = detail::open_group(file_, detail::kToolGroup, w);
    const hid_t g = group.get();
    ToolDescription& t = data_.header.tool;
    t.id = integer(g, "id", w);
    t.name = optional_text(g, "name", w);
    t.shape = text(g, "shape", w);
    t.diameter_m = number(g, "diameter_m", w);
    t.corner_radius_m = number(g, "corner_radius_m", w);
    t.flutes = integer(g, "flutes", w);
    t.helix_angle_rad = number(g, "helix_angle_rad", w);
    t.flute_length_m = number(g, "flute_length_m", w);
    t.runout_m = number(g, "runout_m", w);
    t.runout_angle_rad = number(g, "runout_angle_rad", w);
    t.json = optional_text(g, "json", w);
  }

  void read_material() {
    const std::string w = where("/material");
    Handle group = detail::open_group(file_, detail::kMaterialGroup, w);
    const hid_t g = group.get();
    MaterialDescription& m = data_.header.material;
    m.name = text(g, "name", w);
    m.Ktc_N_per_m2 = number(g, "Ktc_N_per_m2", w);
    m.Krc_N_per_m2 = number(g, "Krc_N_per_m2", w);
    m.Kac_N_per_m2 = number(g, "Kac_N_per_m2", w);
    m.Kte_N_per_m = number(g, "Kte_N_per_m", w);
    m.Kre_N_per_m = number(g, "Kre_N_per_m", w);
    m.Kae_N_per_m = number(g, "Kae_N_per_m", w);
    m.source = optional_text(g, "source", w);
  }

  void read_stock() {
    const std::string w = where("/stock");
    Handle group = detail::open_group(file_, detail::kStockGroup, w);
    data_.header.stock.min_m = detail::read_vector3_attribute(group.get(), "min_m", w);
    data_.header.stock.max_m = detail::read_vector3_attribute(group.get(), "max_m", w);
  }

  void read_simulation() {
    const std::string w = where("/simulation");
    Handle group = detail::open_group(file_, detail::kSimulationGroup, w);
    const hid_t g = group.get();
    ProcessHeader& h = data_.header;
    h.raster_resolution_m = number(g, "raster_resolution_m", w);
    h.state_period_s = number(g, "state_period_s", w);
    h.spindle_direction = integer(g, "spindle_direction", w);
    h.samples_per_tooth = integer(g, "samples_per_tooth", w);
    h.options_json = optional_text(g, "options_json", w);
  }

  // Rows of a table: the length of its first column, which must be one-dimensional.
  std::size_t table_rows(hid_t group, const std::string& table, const char* first, const char* unit,
                         std::size_t limit) {
    const std::string w = where("/" + table + "/" + first);
    const detail::ColumnInfo column = detail::open_column(group, first, unit, w, heap_);
    if (column.rank != 1) {
      throw InputError("has " + std::to_string(column.rank) + " dimensions, expected 1", w);
    }
    if (column.dims[0] > limit) {
      throw InputError("holds " + std::to_string(column.dims[0]) + " rows, more than " +
                           std::to_string(limit) + " (ReadOptions)",
                       w);
    }
    return static_cast<std::size_t>(column.dims[0]);
  }

  template <class Table>
  void read_columns(hid_t group, const std::string& table, Table& out,
                    const std::vector<detail::ColumnSpec<Table>>& columns, std::size_t rows,
                    int flutes) {
    for (const auto& spec : columns) {
      const std::string w = where("/" + table + "/" + spec.name);
      const detail::ColumnInfo column = detail::open_column(group, spec.name, spec.unit, w, heap_);
      const std::size_t width = spec.width == detail::Width::kScalar    ? 0
                                : spec.width == detail::Width::kVector3 ? 3
                                                                        : flutes;
      std::visit(
          [&](auto member) {
            auto& vector = out.*member;
            using Element = typename std::decay_t<decltype(vector)>::value_type;
            if constexpr (std::is_same_v<Element, double>) {
              vector = detail::read_float_column(column, rows, width, w);
            } else if constexpr (std::is_same_v<Element, Eigen::Vector3d>) {
              const auto values = detail::read_float_column(column, rows, width, w);
              vector.resize(rows);
              for (std::size_t i = 0; i < rows; ++i) {
                vector[i] = Eigen::Vector3d(values[3 * i], values[3 * i + 1], values[3 * i + 2]);
              }
            } else {
              const auto values = detail::read_integer_column(column, rows, width, w);
              vector.resize(values.size());
              for (std::size_t i = 0; i < values.size(); ++i) {
                vector[i] = convert<Element>(values[i], i, w);
              }
            }
          },
          spec.member);
    }
  }

  template <class Element>
  static Element convert(std::int64_t value, std::size_t row, const std::string& w) {
    const auto fail = [&](const std::string& expected) {
      throw InputError("row " + std::to_string(row) + ": value " + std::to_string(value) +
                           ", expected " + expected,
                       w);
    };
    if constexpr (std::is_same_v<Element, std::size_t>) {
      if (value < 0) fail("an index >= 0");
      return static_cast<std::size_t>(value);
    } else if constexpr (std::is_same_v<Element, std::uint8_t>) {
      if (value != 0 && value != 1) fail("0 or 1");
      return static_cast<std::uint8_t>(value);
    } else if constexpr (std::is_same_v<Element, std::int8_t>) {
      if (value < 0 || value >= kMotionKindCount) fail("a motion code 0..5");
      return static_cast<std::int8_t>(value);
    } else {
      return value;
    }
  }

  void read_blocks() {
    const std::string w = where("/blocks");
    Handle group = detail::open_group(file_, detail::kBlocksGroup, w);
    const std::size_t rows =
        table_rows(group.get(), "blocks", "block_index", "1", options_.max_blocks);
    detail::BlockColumns columns;
    read_columns(group.get(), "blocks", columns, detail::block_columns(), rows, 0);
    for (std::size_t k = 0; k < rows; ++k) {
      if (columns.source_line[k] < 1 || columns.source_line[k] > INT_MAX) {
        throw InputError("row " + std::to_string(k) + ": line " +
                             std::to_string(columns.source_line[k]) + " out of range",
                         where("/blocks/source_line"));
      }
    }
    data_.blocks = columns.to_rows();
  }

  void read_states() {
    const std::string w = where("/states");
    Handle group = detail::open_group(file_, detail::kStatesGroup, w);
    const std::size_t rows =
        table_rows(group.get(), "states", "t_nominal_s", "s", options_.max_states);
    data_.states.flutes = data_.header.tool.flutes;
    read_columns(group.get(), "states", data_.states, detail::state_columns(), rows,
                 data_.header.tool.flutes);
  }

  hid_t file_;
  std::string source_;
  const ReadOptions& options_;
  const detail::GlobalHeapGuard& heap_;
  ProcessData data_;
};

}  // namespace

ProcessData read_process(const std::filesystem::path& path, const ReadOptions& options) {
  detail::ErrorSilencer silence;
  const std::string source = path.string();
  detail::require_hdf5_file(path, "a process file is an HDF5 file written by `drivecal virtual`");
  const auto heap = detail::GlobalHeapGuard::for_file(path);
  Handle file = detail::file_handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  if (!file) {
    throw InputError("cannot be opened as HDF5 (" + detail::last_hdf5_error() + ")", source,
                     "the file may be truncated or damaged");
  }
  return Reader(file.get(), source, options, heap).read();
}

ProcessData read_process_image(std::span<const std::byte> image, const std::string& source_name,
                               const ReadOptions& options) {
  detail::ErrorSilencer silence;
  constexpr std::size_t kSignatureBytes = 8;
  if (image.size() < kSignatureBytes) {
    throw InputError("is not an HDF5 file image (" + std::to_string(image.size()) + " bytes)",
                     source_name);
  }
  const auto heap = detail::GlobalHeapGuard::for_image(image);
  Handle file = open_image(image);
  if (!file) {
    throw InputError("cannot be opened as HDF5 (" + detail::last_hdf5_error() + ")", source_name,
                     "the file may be truncated or damaged");
  }
  return Reader(file.get(), source_name, options, heap).read();
}

}  // namespace drivecal::process
