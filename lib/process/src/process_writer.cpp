#include "drivecal/process/process_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>
#include <vector>

#include "drivecal/core/error.hpp"
#include "drivecal/process/format.hpp"
#include "hdf5_support.hpp"
#include "layout.hpp"
#include "table_io.hpp"
#include "validation.hpp"

namespace drivecal::process {

using detail::Handle;

void WriterOptions::validate() const {
  if (chunk_rows < 1) throw InputError("chunk_rows is 0, expected >= 1", "WriterOptions");
  if (chunk_rows > (std::size_t{1} << 24)) {
    throw InputError("chunk_rows is " + std::to_string(chunk_rows) + ", expected <= 16777216",
                     "WriterOptions");
  }
  if (deflate_level < 0 || deflate_level > 9) {
    throw InputError("deflate_level is " + std::to_string(deflate_level) + ", expected 0..9",
                     "WriterOptions");
  }
}

namespace {

// Flushes the file's data to disk (fsync). IoError naming the file.
void sync_file(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0 || ::fsync(fd) != 0) {
    const int error = errno;
    if (fd >= 0) ::close(fd);
    throw IoError(std::string("cannot be synced to disk: ") + std::strerror(error), path.string());
  }
  ::close(fd);
}

// Makes the rename durable (fsync of the directory); best effort.
void sync_directory(const std::filesystem::path& path) {
  const auto dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    (void)::fsync(fd);
    ::close(fd);
  }
}

template <class Table, class Write>
void for_each_column(Table& table, const std::vector<detail::ColumnSpec<Table>>& columns,
                     Write&& write) {
  for (std::size_t c = 0; c < columns.size(); ++c) {
    std::visit(
        [&](auto member) {
          auto& vector = table.*member;
          using Element = typename std::decay_t<decltype(vector)>::value_type;
          write(c, columns[c], vector, detail::Element<Element>::file_type(),
                detail::Element<Element>::memory_type(), detail::Element<Element>::kValues);
        },
        columns[c].member);
  }
}

std::size_t column_width(detail::Width width, int flutes) {
  switch (width) {
    case detail::Width::kScalar:
      return 0;
    case detail::Width::kVector3:
      return 3;
    case detail::Width::kFlutes:
      return static_cast<std::size_t>(flutes);
  }
  return 0;
}

void write_header(hid_t file, const ProcessHeader& h, const std::string& where) {
  using namespace detail;
  write_string_attribute(file, "format", kFormatName, where);
  write_integer_attribute(file, "format_version", kFormatVersion, where);
  write_string_attribute(file, "creator", h.creator, where);
  write_string_attribute(file, "creator_version", h.creator_version, where);
  write_string_attribute(file, "created_utc", h.created_utc, where);

  write_string_dataset(file, kProgramDataset, h.program_text, where);
  {
    Handle program = dataset_handle(H5Dopen2(file, kProgramDataset, H5P_DEFAULT));
    const std::string w = where + "/program";
    if (!program) throw IoError("cannot reopen /program (" + last_hdf5_error() + ")", w);
    write_string_attribute(program.get(), "name", h.program_name, w);
    write_string_attribute(program.get(), "sha256", h.program_sha256, w);
  }
  {
    Handle tool = create_group(file, kToolGroup, where);
    const hid_t t = tool.get();
    write_integer_attribute(t, "id", h.tool.id, where);
    write_string_attribute(t, "name", h.tool.name, where);
    write_string_attribute(t, "shape", h.tool.shape, where);
    write_double_attribute(t, "diameter_m", h.tool.diameter_m, where);
    write_double_attribute(t, "corner_radius_m", h.tool.corner_radius_m, where);
    write_integer_attribute(t, "flutes", h.tool.flutes, where);
    write_double_attribute(t, "helix_angle_rad", h.tool.helix_angle_rad, where);
    write_double_attribute(t, "flute_length_m", h.tool.flute_length_m, where);
    write_double_attribute(t, "runout_m", h.tool.runout_m, where);
    write_double_attribute(t, "runout_angle_rad", h.tool.runout_angle_rad, where);
    if (!h.tool.json.empty()) write_string_attribute(t, "json", h.tool.json, where);
  }
  {
    Handle material = create_group(file, kMaterialGroup, where);
    const hid_t m = material.get();
    write_string_attribute(m, "name", h.material.name, where);
    write_double_attribute(m, "Ktc_N_per_m2", h.material.Ktc_N_per_m2, where);
    write_double_attribute(m, "Krc_N_per_m2", h.material.Krc_N_per_m2, where);
    write_double_attribute(m, "Kac_N_per_m2", h.material.Kac_N_per_m2, where);
    write_double_attribute(m, "Kte_N_per_m", h.material.Kte_N_per_m, where);
    write_double_attribute(m, "Kre_N_per_m", h.material.Kre_N_per_m, where);
    write_double_attribute(m, "Kae_N_per_m", h.material.Kae_N_per_m, where);
    if (!h.material.source.empty()) write_string_attribute(m, "source", h.material.source, where);
  }
  {
    Handle stock = create_group(file, kStockGroup, where);
    write_vector3_attribute(stock.get(), "min_m", h.stock.min_m, where);
    write_vector3_attribute(stock.get(), "max_m", h.stock.max_m, where);
  }
  {
    Handle simulation = create_group(file, kSimulationGroup, where);
    const hid_t s = simulation.get();
    write_double_attribute(s, "raster_resolution_m", h.raster_resolution_m, where);
    write_double_attribute(s, "state_period_s", h.state_period_s, where);
    write_integer_attribute(s, "spindle_direction", h.spindle_direction, where);
    write_integer_attribute(s, "samples_per_tooth", h.samples_per_tooth, where);
    if (!h.options_json.empty()) write_string_attribute(s, "options_json", h.options_json, where);
  }
}

}  // namespace

struct ProcessWriter::Impl {
  std::filesystem::path path;
  std::filesystem::path temporary;
  std::string source;  // path as named in messages
  ProcessHeader header;
  WriterOptions options;
  Handle file;
  Handle states_group;
  std::vector<Handle> state_datasets;  // in detail::state_columns() order
  StateTable buffer;                   // rows not yet written
  std::size_t rows_on_disk = 0;
  ProcessState last;
  bool has_last = false;
  // What finish() checks the blocks against.
  std::vector<std::size_t> block_index;
  std::vector<std::int64_t> block_number;
  std::vector<double> s_in_block_m;
  std::vector<double> s_total_m;
  bool finished = false;
  bool failed = false;
  bool aborted = false;  // the temporary file was removed

  std::size_t rows() const { return rows_on_disk + buffer.size(); }

  void flush() {
    if (buffer.empty()) return;
    const std::string where = source + ".tmp: /states";
    for_each_column(buffer, detail::state_columns(),
                    [&](std::size_t c, const auto& spec, const auto& vector, hid_t /*file_type*/,
                        hid_t memory_type, std::size_t /*values*/) {
                      detail::append_column(state_datasets[c].get(), memory_type, vector.data(),
                                            rows_on_disk, buffer.size(),
                                            column_width(spec.width, header.tool.flutes),
                                            where + "/" + spec.name);
                    });
    rows_on_disk += buffer.size();
    buffer.clear();
  }

  void close_file() {
    state_datasets.clear();
    states_group.reset();
    if (file && !file.close()) {
      throw IoError("cannot be closed (" + detail::last_hdf5_error() + ")", temporary.string());
    }
  }

  void remove_temporary() noexcept {
    state_datasets.clear();
    states_group.reset();
    file.reset();
    std::error_code ec;
    std::filesystem::remove(temporary, ec);
  }
};

ProcessWriter::ProcessWriter(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
ProcessWriter::ProcessWriter(ProcessWriter&&) noexcept = default;
ProcessWriter& ProcessWriter::operator=(ProcessWriter&& other) noexcept {
  if (this != &other) {
    abort();
    impl_ = std::move(other.impl_);
  }
  return *this;
}
ProcessWriter::~ProcessWriter() { abort(); }

ProcessWriter ProcessWriter::create(const std::filesystem::path& path, const ProcessHeader& header,
                                    const WriterOptions& options) {
  detail::ErrorSilencer silence;
  options.validate();
  header.validate(path.string());
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->temporary = path;
  impl->temporary += ".tmp";
  impl->source = path.string();
  impl->header = header;
  impl->options = options;
  impl->buffer.flutes = header.tool.flutes;
  impl->buffer.reserve(options.chunk_rows);
  ProcessWriter writer(std::move(impl));
  Impl& w = *writer.impl_;
  const std::string where = w.temporary.string();

  std::error_code ec;
  std::filesystem::remove(w.temporary, ec);   // a leftover of an earlier failed run
  Handle fapl = detail::swmr_capable_fapl();  // libver v110: checksummed superblock 3
  w.file =
      detail::file_handle(H5Fcreate(w.temporary.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()));
  if (!w.file) {
    throw IoError("cannot be created (" + detail::last_hdf5_error() + ")", where,
                  "the process file is written next to its final name, then renamed");
  }
  write_header(w.file.get(), header, where);
  w.states_group = detail::create_group(w.file.get(), detail::kStatesGroup, where);
  for (const auto& spec : detail::state_columns()) {
    std::visit(
        [&](auto member) {
          using Element = typename std::decay_t<decltype(w.buffer.*member)>::value_type;
          w.state_datasets.push_back(detail::create_column(
              w.states_group.get(), spec.name, detail::Element<Element>::file_type(),
              column_width(spec.width, header.tool.flutes), options.chunk_rows,
              options.deflate_level, spec.unit, spec.description, where + ": /states"));
        },
        spec.member);
  }
  return writer;
}

void ProcessWriter::append(const ProcessState& state) {
  if (!impl_ || impl_->finished) throw InputError("the writer is closed", "ProcessWriter");
  Impl& w = *impl_;
  if (w.failed) throw IoError("an earlier write failed", w.temporary.string());
  detail::ErrorSilencer silence;
  detail::check_state(state, w.has_last ? &w.last : nullptr, w.rows(), w.header.tool.flutes,
                      w.header.state_period_s, w.source);
  w.buffer.append(state);
  w.block_index.push_back(state.block_index);
  w.block_number.push_back(state.block_number);
  w.s_in_block_m.push_back(state.s_in_block_m);
  w.s_total_m.push_back(state.s_total_m);
  w.last = state;
  w.has_last = true;
  if (w.buffer.size() >= w.options.chunk_rows) {
    try {
      w.flush();
    } catch (...) {
      w.failed = true;
      throw;
    }
  }
}

void ProcessWriter::finish(std::span<const ProcessBlock> blocks) {
  if (!impl_ || impl_->finished) throw InputError("the writer is closed", "ProcessWriter");
  Impl& w = *impl_;
  if (w.failed) throw IoError("an earlier write failed", w.temporary.string());
  detail::ErrorSilencer silence;
  try {
    std::vector<ProcessBlock> rows(blocks.begin(), blocks.end());
    // The ranges are computed here; check the rest as the reader would.
    detail::check_blocks(rows, w.source);
    const auto ranges = detail::check_states_against_blocks(rows, w.block_index, w.block_number,
                                                            w.s_in_block_m, w.s_total_m, w.source);
    for (std::size_t k = 0; k < rows.size(); ++k) {
      rows[k].first_state = ranges[k].first;
      rows[k].state_count = ranges[k].count;
    }
    w.flush();
    const std::string where = w.temporary.string();
    Handle group = detail::create_group(w.file.get(), detail::kBlocksGroup, where);
    auto columns = detail::BlockColumns::from_rows(rows);
    for_each_column(columns, detail::block_columns(),
                    [&](std::size_t /*c*/, const auto& spec, const auto& vector, hid_t file_type,
                        hid_t memory_type, std::size_t /*values*/) {
                      const std::size_t width = column_width(spec.width, 0);
                      Handle dataset =
                          detail::create_column(group.get(), spec.name, file_type, width,
                                                w.options.chunk_rows, w.options.deflate_level,
                                                spec.unit, spec.description, where + ": /blocks");
                      detail::append_column(dataset.get(), memory_type, vector.data(), 0,
                                            rows.size(), width, where + ": /blocks/" + spec.name);
                      if (std::string_view(spec.name) == "motion") {
                        detail::write_string_attribute(dataset.get(), "codes", detail::kMotionCodes,
                                                       where + ": /blocks/motion");
                      }
                    });
    group.reset();
    w.close_file();
    if (w.options.sync_to_disk) sync_file(w.temporary);
    std::error_code ec;
    std::filesystem::rename(w.temporary, w.path, ec);
    if (ec) {
      throw IoError("cannot be renamed to " + w.path.string() + ": " + ec.message(),
                    w.temporary.string());
    }
    if (w.options.sync_to_disk) sync_directory(w.path);
    w.finished = true;
  } catch (...) {
    w.failed = true;
    w.aborted = true;
    w.remove_temporary();
    throw;
  }
}

void ProcessWriter::abort() noexcept {
  if (!impl_ || impl_->finished || impl_->aborted) return;
  detail::ErrorSilencer silence;
  impl_->remove_temporary();
  impl_->failed = true;
  impl_->aborted = true;
}

std::size_t ProcessWriter::rows() const noexcept { return impl_ ? impl_->rows() : 0; }
bool ProcessWriter::finished() const noexcept { return impl_ && impl_->finished; }
const std::filesystem::path& ProcessWriter::path() const noexcept {
  static const std::filesystem::path empty;
  return impl_ ? impl_->path : empty;
}
std::filesystem::path ProcessWriter::temporary_path() const {
  return impl_ ? impl_->temporary : std::filesystem::path();
}

void write_process(const std::filesystem::path& path, const ProcessData& data,
                   const WriterOptions& options) {
  data.states.check_lengths(path.string() + ": /states");
  if (data.states.flutes != data.header.tool.flutes) {
    throw InputError("tooth columns are " + std::to_string(data.states.flutes) +
                         " wide, the tool has " + std::to_string(data.header.tool.flutes) +
                         " flutes",
                     path.string() + ": /states");
  }
  ProcessWriter writer = ProcessWriter::create(path, data.header, options);
  for (std::size_t i = 0; i < data.states.size(); ++i) writer.append(data.states.row(i));
  writer.finish(data.blocks);
}

}  // namespace drivecal::process
