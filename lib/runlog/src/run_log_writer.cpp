#include "drivecal/runlog/run_log_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <limits>
#include <mutex>
#include <set>
#include <thread>

#include "drivecal/core/error.hpp"
#include "drivecal/core/version.hpp"
#include "drivecal/hdf5/support.hpp"
#include "format.hpp"
#include "ring.hpp"

namespace drivecal::runlog {

using hdf5::Handle;

void WriterOptions::validate() const {
  if (!(flush_interval_s >= 0.01 && flush_interval_s <= 60.0)) {
    throw InputError(
        "flush_interval_s = " + std::to_string(flush_interval_s) + " must lie in [0.01, 60]",
        "WriterOptions::flush_interval_s");
  }
  if (!(poll_interval_s >= 0.001 && poll_interval_s <= flush_interval_s)) {
    throw InputError("poll_interval_s = " + std::to_string(poll_interval_s) +
                         " must lie in [0.001, flush_interval_s]",
                     "WriterOptions::poll_interval_s");
  }
  if (chunk_rows < 16 || chunk_rows > (std::size_t{1} << 20)) {
    throw InputError("chunk_rows = " + std::to_string(chunk_rows) + " must lie in [16, 1048576]",
                     "WriterOptions::chunk_rows");
  }
}

namespace {

// Spins of a multi-producer push on a held lock before the row is dropped (a few µs).
constexpr int kMaxLockSpins = 4096;

// One table being written: its ring, its datasets and the rows drained but not yet written.
struct TableState {
  TableSpec spec;
  std::string where;  // "<file>: /<table>"
  detail::Ring ring;
  bool multi_producer = false;
  std::atomic_flag producer_lock = ATOMIC_FLAG_INIT;

  Handle group;
  std::vector<Handle> datasets;       // numeric columns
  std::vector<Handle> text_datasets;  // text columns
  std::vector<Handle> text_types;     // fixed-length string type of each text column

  std::vector<std::vector<double>> pending;     // per numeric column
  std::vector<std::vector<char>> pending_text;  // per text column, max_bytes + 1 per row
  std::size_t pending_rows = 0;
  std::uint64_t written_rows = 0;

  std::atomic<std::uint64_t> pushed{0};
  std::atomic<std::uint64_t> dropped{0};
  std::atomic<std::uint64_t> rejected{0};
  std::atomic<std::uint64_t> written{0};
  std::atomic<std::uint64_t> flushed{0};

  static std::vector<std::size_t> text_sizes(const TableSpec& spec) {
    std::vector<std::size_t> sizes;
    for (const TextColumn& c : spec.text_columns) sizes.push_back(c.max_bytes);
    return sizes;
  }

  TableState(TableSpec s, const std::string& file_where)
      : spec(std::move(s)),
        where(file_where + ": /" + spec.name),
        ring(spec.ring_rows, spec.columns.size(), text_sizes(spec)),
        multi_producer(spec.multi_producer),
        pending(spec.columns.size()),
        pending_text(spec.text_columns.size()) {}
};

// Links stay "compact" (inside the group's checksummed object header) up to this many; beyond,
// HDF5 moves them to "dense" storage, a fractal heap whose blocks carry no checksum and on whose
// damage libhdf5 1.10 crashes (found by fuzz_run_log_reader). Above kMaxColumns, so never.
constexpr unsigned kMaxCompactLinks = 512;
constexpr unsigned kMinDenseLinks = 400;
// The same for attributes (the root holds about 15): compact in the object header.
constexpr unsigned kMaxCompactAttributes = 64;
constexpr unsigned kMinDenseAttributes = 48;

Handle creation_ordered(hid_t plist_class) {
  Handle plist = hdf5::plist_handle(H5Pcreate(plist_class));
  if (!plist ||
      H5Pset_link_creation_order(plist.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED) < 0 ||
      H5Pset_link_phase_change(plist.get(), kMaxCompactLinks, kMinDenseLinks) < 0 ||
      H5Pset_attr_phase_change(plist.get(), kMaxCompactAttributes, kMinDenseAttributes) < 0) {
    throw IoError("cannot set up a property list (" + hdf5::last_hdf5_error() + ")", "HDF5");
  }
  return plist;
}

Handle fixed_string_type(std::size_t max_bytes, const std::string& where) {
  Handle type = hdf5::type_handle(H5Tcopy(H5T_C_S1));
  if (!type || H5Tset_size(type.get(), max_bytes + 1) < 0 ||
      H5Tset_strpad(type.get(), H5T_STR_NULLTERM) < 0 ||
      H5Tset_cset(type.get(), H5T_CSET_UTF8) < 0) {
    throw IoError("cannot make a string type (" + hdf5::last_hdf5_error() + ")", where);
  }
  return type;
}

Handle create_dataset(hid_t group, const std::string& name, hid_t type, const void* fill,
                      std::size_t chunk_rows, const std::string& where) {
  const hsize_t initial = 0;
  const hsize_t unlimited = H5S_UNLIMITED;
  const hsize_t chunk = chunk_rows;
  Handle space = hdf5::space_handle(H5Screate_simple(1, &initial, &unlimited));
  Handle dcpl = hdf5::plist_handle(H5Pcreate(H5P_DATASET_CREATE));
  if (!space || !dcpl || H5Pset_chunk(dcpl.get(), 1, &chunk) < 0 ||
      (fill != nullptr && H5Pset_fill_value(dcpl.get(), type, fill) < 0)) {
    throw IoError("cannot set up the dataset (" + hdf5::last_hdf5_error() + ")", where);
  }
  Handle dataset = hdf5::dataset_handle(
      H5Dcreate2(group, name.c_str(), type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT));
  if (!dataset) {
    throw IoError("cannot create the dataset (" + hdf5::last_hdf5_error() + ")", where);
  }
  return dataset;
}

// Extends `dataset` from `start` by `count` rows and writes them.
void append(hid_t dataset, hid_t memory_type, hsize_t start, hsize_t count, const void* data,
            const std::string& where) {
  const hsize_t extent = start + count;
  if (H5Dset_extent(dataset, &extent) < 0) {
    throw IoError("cannot extend the dataset (" + hdf5::last_hdf5_error() + ")", where);
  }
  Handle file_space = hdf5::space_handle(H5Dget_space(dataset));
  Handle memory_space = hdf5::space_handle(H5Screate_simple(1, &count, nullptr));
  if (!file_space || !memory_space ||
      H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, &start, nullptr, &count, nullptr) < 0 ||
      H5Dwrite(dataset, memory_type, memory_space.get(), file_space.get(), H5P_DEFAULT, data) < 0) {
    throw IoError(
        "cannot write " + std::to_string(count) + " rows (" + hdf5::last_hdf5_error() + ")", where);
  }
}

}  // namespace

class RunLogWriter::Impl {
 public:
  Impl(const std::filesystem::path& path, const RunHeader& header, std::vector<TableSpec> specs,
       const WriterOptions& options);
  ~Impl() { stop_thread(); }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  bool push(TableId id, std::span<const double> values,
            std::span<const std::string_view> texts) noexcept {
    if (id >= tables_.size() || !accepting_.load(std::memory_order_relaxed)) return false;
    TableState& t = *tables_[id];
    if (values.size() != t.ring.values() || texts.size() != t.ring.texts()) {
      t.rejected.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    bool ok = false;
    if (t.multi_producer) {
      // The other producer holds the lock for one memcpy. Spin a bounded number of times: if it
      // was preempted while holding it, drop the row rather than wait for it (a real-time thread
      // must not wait for a lower-priority one).
      int tries = 0;
      while (t.producer_lock.test_and_set(std::memory_order_acquire)) {
        if (++tries >= kMaxLockSpins) {
          t.dropped.fetch_add(1, std::memory_order_relaxed);
          return false;
        }
      }
      ok = t.ring.push(values, texts);
      t.producer_lock.clear(std::memory_order_release);
    } else {
      ok = t.ring.push(values, texts);
    }
    (ok ? t.pushed : t.dropped).fetch_add(1, std::memory_order_relaxed);
    return ok;
  }

  void flush();
  void close(const RunEnd& end);

  std::filesystem::path path_;
  std::string where_;
  WriterOptions options_;
  std::vector<std::unique_ptr<TableState>> tables_;
  std::atomic<bool> accepting_{true};
  bool closed_ = false;

  std::string failure() const {
    std::lock_guard lock(failure_mutex_);
    return failure_;
  }

 private:
  void create_layout(const RunHeader& header, std::vector<TableSpec> specs);
  void thread_loop() noexcept;
  void stop_thread() noexcept;
  void drain_locked() noexcept;
  void write_locked(bool only_full_chunks);
  void flush_file_locked();
  void fail_locked(const std::string& what) noexcept;
  void finalize(const RunEnd& end);

  Handle file_;
  int sync_fd_ = -1;
  bool unflushed_ = false;

  std::mutex io_mutex_;  // HDF5 calls and the consumer side of the rings
  mutable std::mutex failure_mutex_;
  std::string failure_;
  std::atomic<bool> failed_{false};

  std::mutex wake_mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread thread_;
};

RunLogWriter::Impl::Impl(const std::filesystem::path& path, const RunHeader& header,
                         std::vector<TableSpec> specs, const WriterOptions& options)
    : path_(path), where_(path.string()), options_(options) {
  options_.validate();
  header.validate();
  if (specs.empty()) throw InputError("no table", "RunLogWriter", "register at least one table");
  std::set<std::string, std::less<>> names;
  for (const TableSpec& spec : specs) {
    spec.validate();
    if (!names.insert(spec.name).second) {
      throw InputError("duplicate table name '" + spec.name + "'", "RunLogWriter");
    }
  }
  for (const auto& [key, value] : header.attributes) {
    (void)value;
    if (names.count(key) > 0) {
      throw InputError("attribute '" + key + "' has the name of a table", "RunHeader::attributes");
    }
  }

  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !options_.overwrite) {
    throw InputError("exists already", where_,
                     "a run log is never overwritten: choose another name (or ask for "
                     "overwriting explicitly)");
  }
  const std::filesystem::path parent =
      path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(parent, ec)) {
    throw IoError("directory " + parent.string() + " does not exist", where_);
  }

  hdf5::ErrorSilencer silence;
  Handle fcpl = creation_ordered(H5P_FILE_CREATE);
  Handle fapl = hdf5::swmr_capable_fapl();
  file_ = hdf5::file_handle(H5Fcreate(
      path.c_str(), options_.overwrite ? H5F_ACC_TRUNC : H5F_ACC_EXCL, fcpl.get(), fapl.get()));
  if (!file_) {
    throw IoError("cannot create the file (" + hdf5::last_hdf5_error() + ")", where_,
                  "check that the directory is writable and no program holds the file open");
  }
  try {
    create_layout(header, std::move(specs));
  } catch (...) {
    // Leave nothing half-made behind: the file is ours (created just now, exclusively).
    tables_.clear();
    file_.reset();
    std::filesystem::remove(path, ec);
    throw;
  }
  if (options_.sync_to_disk) sync_fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  thread_ = std::thread([this] { thread_loop(); });
}

void RunLogWriter::Impl::create_layout(const RunHeader& header, std::vector<TableSpec> specs) {
  const hid_t root = file_.get();
  const std::string root_where = where_ + ": /";
  hdf5::write_string_attribute(root, detail::kAttrFormat, detail::kFormat, root_where);
  hdf5::write_integer_attribute(root, detail::kAttrFormatVersion, detail::kFormatVersion,
                                root_where);
  hdf5::write_string_attribute(
      root, detail::kAttrToolVersion,
      header.tool_version.empty() ? std::string("drivecal ") + kVersion : header.tool_version,
      root_where);
  hdf5::write_string_attribute(
      root, detail::kAttrStartTime,
      header.start_time_utc.empty() ? utc_now_iso8601() : header.start_time_utc, root_where);
  const std::pair<const char*, const std::string*> optional_strings[] = {
      {detail::kAttrMachine, &header.machine},
      {detail::kAttrProfilePath, &header.profile_path},
      {detail::kAttrProfileSha, &header.profile_sha256},
      {detail::kAttrProcessPath, &header.process_path},
      {detail::kAttrProcessSha, &header.process_sha256}};
  for (const auto& [name, value] : optional_strings) {
    if (!value->empty()) hdf5::write_string_attribute(root, name, *value, root_where);
  }
  for (const auto& [key, value] : header.attributes) {
    hdf5::write_string_attribute(root, key, value, root_where);
  }
  hdf5::write_integer_attribute(root, detail::kAttrComplete, 0, root_where);
  hdf5::write_string_attribute(root, detail::kAttrStopReason, detail::kUnfinishedReason,
                               root_where);

  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (TableSpec& spec : specs) {
    auto t = std::make_unique<TableState>(std::move(spec), where_);
    Handle gcpl = creation_ordered(H5P_GROUP_CREATE);
    t->group = hdf5::group_handle(
        H5Gcreate2(root, t->spec.name.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT));
    if (!t->group) {
      throw IoError("cannot create the group (" + hdf5::last_hdf5_error() + ")", t->where);
    }
    hdf5::write_double_attribute(t->group.get(), detail::kAttrRate, t->spec.rate_hz, t->where);
    for (const auto& [key, value] : t->spec.attributes) {
      hdf5::write_string_attribute(t->group.get(), key, value, t->where);
    }
    for (const Column& c : t->spec.columns) {
      const std::string where = t->where + "/" + c.name;
      t->datasets.push_back(
          create_dataset(t->group.get(), c.name, H5T_IEEE_F64LE, &nan, options_.chunk_rows, where));
      hdf5::write_string_attribute(t->datasets.back().get(), detail::kAttrUnit, c.unit, where);
    }
    for (const TextColumn& c : t->spec.text_columns) {
      const std::string where = t->where + "/" + c.name;
      t->text_types.push_back(fixed_string_type(c.max_bytes, where));
      t->text_datasets.push_back(create_dataset(t->group.get(), c.name, t->text_types.back().get(),
                                                nullptr, options_.chunk_rows, where));
    }
    tables_.push_back(std::move(t));
  }
  if (H5Fstart_swmr_write(file_.get()) < 0) {
    throw IoError("cannot switch the file to SWMR writing (" + hdf5::last_hdf5_error() + ")",
                  where_);
  }
}

void RunLogWriter::Impl::drain_locked() noexcept {
  // Allocation here is fine: this is the writer thread (or flush/close), never the producer.
  for (auto& tp : tables_) {
    TableState& t = *tp;
    const std::uint64_t begin = t.ring.tail();
    const std::uint64_t end = t.ring.readable_end();
    if (end == begin) continue;
    const bool keep = !failed_.load();
    if (keep) {
      try {
        for (std::uint64_t s = begin; s < end; ++s) {
          const double* row = t.ring.row(s);
          for (std::size_t j = 0; j < t.pending.size(); ++j) t.pending[j].push_back(row[j]);
          for (std::size_t k = 0; k < t.pending_text.size(); ++k) {
            const char* text = t.ring.text(s, k);
            t.pending_text[k].insert(t.pending_text[k].end(), text,
                                     text + t.ring.text_bytes(k) + 1);
          }
        }
        t.pending_rows += static_cast<std::size_t>(end - begin);
      } catch (const std::bad_alloc&) {
        fail_locked("out of memory while buffering rows");
      }
    }
    t.ring.release_until(end);
  }
}

void RunLogWriter::Impl::write_locked(bool only_full_chunks) {
  for (auto& tp : tables_) {
    TableState& t = *tp;
    if (t.pending_rows == 0) continue;
    if (only_full_chunks && t.pending_rows < options_.chunk_rows) continue;
    const hsize_t start = t.written_rows;
    const hsize_t count = t.pending_rows;
    for (std::size_t j = 0; j < t.datasets.size(); ++j) {
      append(t.datasets[j].get(), H5T_NATIVE_DOUBLE, start, count, t.pending[j].data(),
             t.where + "/" + t.spec.columns[j].name);
      t.pending[j].clear();
    }
    for (std::size_t k = 0; k < t.text_datasets.size(); ++k) {
      append(t.text_datasets[k].get(), t.text_types[k].get(), start, count,
             t.pending_text[k].data(), t.where + "/" + t.spec.text_columns[k].name);
      t.pending_text[k].clear();
    }
    t.written_rows += count;
    t.pending_rows = 0;
    t.written.store(t.written_rows);
    unflushed_ = true;
  }
}

void RunLogWriter::Impl::flush_file_locked() {
  write_locked(false);
  if (!unflushed_) return;
  for (auto& tp : tables_) {
    for (std::size_t j = 0; j < tp->datasets.size(); ++j) {
      if (H5Dflush(tp->datasets[j].get()) < 0) {
        throw IoError("cannot flush (" + hdf5::last_hdf5_error() + ")",
                      tp->where + "/" + tp->spec.columns[j].name);
      }
    }
    for (std::size_t k = 0; k < tp->text_datasets.size(); ++k) {
      if (H5Dflush(tp->text_datasets[k].get()) < 0) {
        throw IoError("cannot flush (" + hdf5::last_hdf5_error() + ")",
                      tp->where + "/" + tp->spec.text_columns[k].name);
      }
    }
  }
  if (H5Fflush(file_.get(), H5F_SCOPE_LOCAL) < 0) {
    throw IoError("cannot flush the file (" + hdf5::last_hdf5_error() + ")", where_);
  }
  if (sync_fd_ >= 0 && ::fsync(sync_fd_) != 0) {
    throw IoError("fsync failed", where_);
  }
  unflushed_ = false;
  for (auto& tp : tables_) tp->flushed.store(tp->written_rows);
}

void RunLogWriter::Impl::fail_locked(const std::string& what) noexcept {
  if (failed_.exchange(true)) return;
  try {
    std::lock_guard lock(failure_mutex_);
    failure_ = what;
  } catch (...) {  // NOLINT(bugprone-empty-catch): the flag alone marks the failure
  }
  // As the capture writer does (docs/capture-format.md, "Write failure"): HDF5's in-memory
  // state is now ahead of the file; fence the descriptor HDF5 writes through so that no later
  // write (not even HDF5's clean-up) records extents of rows that never reached the disk.
  void* handle = nullptr;
  if (H5Fget_vfd_handle(file_.get(), H5P_DEFAULT, &handle) >= 0 && handle != nullptr) {
    const int hdf5_fd = *static_cast<int*>(handle);  // the sec2 driver's descriptor
    const int read_only = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
    if (read_only >= 0) {
      ::dup2(read_only, hdf5_fd);
      ::close(read_only);
    }
  }
}

void RunLogWriter::Impl::thread_loop() noexcept {
  hdf5::ErrorSilencer silence;  // HDF5 error printing is per thread
  using Clock = std::chrono::steady_clock;
  const auto poll = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options_.poll_interval_s));
  const auto interval = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options_.flush_interval_s));
  auto next_flush = Clock::now() + interval;
  std::unique_lock wake(wake_mutex_);
  while (!stop_) {
    if (wake_.wait_for(wake, poll, [this] { return stop_; })) break;
    wake.unlock();
    {
      std::lock_guard io(io_mutex_);
      drain_locked();
      if (!failed_.load()) {
        try {
          const auto now = Clock::now();
          if (now >= next_flush) {
            flush_file_locked();
            next_flush += interval;
            if (next_flush < Clock::now()) next_flush = Clock::now() + interval;
          } else {
            write_locked(true);
          }
        } catch (const Error& e) {
          fail_locked(e.what());
        } catch (const std::exception& e) {
          fail_locked(e.what());
        }
      }
    }
    wake.lock();
  }
}

void RunLogWriter::Impl::stop_thread() noexcept {
  {
    std::lock_guard lock(wake_mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void RunLogWriter::Impl::flush() {
  if (closed_) throw InputError("the run log is closed", where_);
  hdf5::ErrorSilencer silence;
  std::lock_guard io(io_mutex_);
  drain_locked();
  if (!failed_.load()) {
    try {
      flush_file_locked();
    } catch (const Error& e) {
      fail_locked(e.what());
    }
  }
  if (failed_.load()) {
    throw IoError("writing failed: " + failure(), where_,
                  "the rows flushed before the failure stay readable");
  }
}

void RunLogWriter::Impl::close(const RunEnd& end) {
  if (closed_) throw InputError("the run log is closed already", where_);
  if (end.stop_reason.empty()) {
    throw InputError("stop_reason is empty", "RunEnd::stop_reason", "say why the run ended");
  }
  for (const auto& [key, value] : end.attributes) {
    (void)value;
    if (!is_valid_name(key) || detail::is_reserved_root_attribute(key)) {
      throw InputError("attribute name '" + key + "' is invalid or reserved", "RunEnd::attributes");
    }
  }
  hdf5::ErrorSilencer silence;
  accepting_.store(false);
  stop_thread();
  closed_ = true;
  {
    std::lock_guard io(io_mutex_);
    drain_locked();
    if (!failed_.load()) {
      try {
        flush_file_locked();
      } catch (const Error& e) {
        fail_locked(e.what());
      }
    }
  }
  if (failed_.load()) {
    std::uint64_t flushed = 0;
    for (auto& tp : tables_) flushed += tp->flushed.load();
    for (auto& tp : tables_) {
      tp->datasets.clear();
      tp->text_datasets.clear();
      tp->group.reset();
    }
    file_.reset();
    if (sync_fd_ >= 0) ::close(sync_fd_);
    sync_fd_ = -1;
    throw IoError("writing failed: " + failure(), where_,
                  std::to_string(flushed) +
                      " rows were flushed and stay readable (read_run_log, h5py with swmr=True); "
                      "the file stays marked unfinished");
  }
  finalize(end);
}

void RunLogWriter::Impl::finalize(const RunEnd& end) {
  for (auto& tp : tables_) {
    tp->datasets.clear();
    tp->text_datasets.clear();
    tp->text_types.clear();
    tp->group.reset();
  }
  const bool closed = file_.close();
  try {
    if (!closed) {
      throw IoError("cannot close the file after writing (" + hdf5::last_hdf5_error() + ")",
                    where_);
    }
    Handle fapl = hdf5::swmr_capable_fapl();
    Handle file = hdf5::file_handle(H5Fopen(path_.c_str(), H5F_ACC_RDWR, fapl.get()));
    if (!file) {
      throw IoError("cannot reopen the file (" + hdf5::last_hdf5_error() + ")", where_);
    }
    const std::string root_where = where_ + ": /";
    for (auto& tp : tables_) {
      Handle group = hdf5::group_handle(H5Gopen2(file.get(), tp->spec.name.c_str(), H5P_DEFAULT));
      if (!group)
        throw IoError("cannot reopen the table (" + hdf5::last_hdf5_error() + ")", tp->where);
      hdf5::write_integer_attribute(group.get(), detail::kAttrRows,
                                    static_cast<std::int64_t>(tp->written_rows), tp->where);
      hdf5::write_integer_attribute(
          group.get(), detail::kAttrDropped,
          static_cast<std::int64_t>(tp->dropped.load() + tp->rejected.load()), tp->where);
    }
    for (const auto& [key, value] : end.attributes) {
      hdf5::write_string_attribute(file.get(), key, value, root_where);
    }
    hdf5::write_integer_attribute(file.get(), detail::kAttrComplete, end.complete ? 1 : 0,
                                  root_where);
    hdf5::write_string_attribute(file.get(), detail::kAttrStopReason, end.stop_reason, root_where);
    hdf5::write_string_attribute(file.get(), detail::kAttrEndTime, utc_now_iso8601(), root_where);
    if (!file.close()) {
      throw IoError("cannot close the file (" + hdf5::last_hdf5_error() + ")", where_);
    }
    if (sync_fd_ >= 0) (void)::fsync(sync_fd_);
  } catch (const Error& e) {
    if (sync_fd_ >= 0) ::close(sync_fd_);
    sync_fd_ = -1;
    throw IoError("the final attributes could not be written: " + e.what_part(), e.where(),
                  "the rows stay readable; the file stays marked unfinished");
  }
  if (sync_fd_ >= 0) ::close(sync_fd_);
  sync_fd_ = -1;
}

RunLogWriter::RunLogWriter(const std::filesystem::path& path, const RunHeader& header,
                           std::vector<TableSpec> tables, const WriterOptions& options)
    : impl_(std::make_unique<Impl>(path, header, std::move(tables), options)) {}

RunLogWriter::RunLogWriter(RunLogWriter&&) noexcept = default;

RunLogWriter& RunLogWriter::operator=(RunLogWriter&& other) noexcept {
  if (this != &other) {
    if (impl_ && !impl_->closed_) {
      try {
        impl_->close({false, "run log writer replaced before close()", {}});
      } catch (...) {  // NOLINT(bugprone-empty-catch): nothing to report to in a move
      }
    }
    impl_ = std::move(other.impl_);
  }
  return *this;
}

RunLogWriter::~RunLogWriter() {
  if (impl_ && !impl_->closed_) {
    try {
      impl_->close({false, "run log writer destroyed before close()", {}});
    } catch (...) {  // NOLINT(bugprone-empty-catch): destructors must not throw
    }
  }
}

namespace {
RunLogWriter::Impl& require(const std::unique_ptr<RunLogWriter::Impl>& impl) {
  if (!impl) throw InputError("the writer was moved from", "RunLogWriter");
  return *impl;
}
}  // namespace

const std::filesystem::path& RunLogWriter::path() const noexcept {
  static const std::filesystem::path none;
  return impl_ ? impl_->path_ : none;
}

std::size_t RunLogWriter::table_count() const noexcept { return impl_ ? impl_->tables_.size() : 0; }

const TableSpec& RunLogWriter::spec(TableId table) const {
  const Impl& impl = require(impl_);
  if (table >= impl.tables_.size()) {
    throw InputError("no table with id " + std::to_string(table), impl.where_);
  }
  return impl.tables_[table]->spec;
}

TableId RunLogWriter::table(std::string_view name) const {
  const Impl& impl = require(impl_);
  for (std::size_t i = 0; i < impl.tables_.size(); ++i) {
    if (impl.tables_[i]->spec.name == name) return i;
  }
  throw InputError("no table '" + std::string(name) + "'", impl.where_,
                   "register it in the specs given to the writer");
}

std::size_t RunLogWriter::column(TableId table_id, std::string_view name) const {
  const TableSpec& s = spec(table_id);
  const std::size_t j = s.column_index(name);
  if (j == s.columns.size()) {
    throw InputError("no numeric column '" + std::string(name) + "'",
                     impl_->where_ + ": /" + s.name);
  }
  return j;
}

std::size_t RunLogWriter::text_column(TableId table_id, std::string_view name) const {
  const TableSpec& s = spec(table_id);
  const std::size_t j = s.text_column_index(name);
  if (j == s.text_columns.size()) {
    throw InputError("no text column '" + std::string(name) + "'", impl_->where_ + ": /" + s.name);
  }
  return j;
}

bool RunLogWriter::push(TableId table_id, std::span<const double> values) noexcept {
  return impl_ && impl_->push(table_id, values, {});
}

bool RunLogWriter::push(TableId table_id, std::span<const double> values,
                        std::span<const std::string_view> texts) noexcept {
  return impl_ && impl_->push(table_id, values, texts);
}

WriterStats RunLogWriter::stats(TableId table_id) const noexcept {
  WriterStats s;
  if (!impl_ || table_id >= impl_->tables_.size()) return s;
  const TableState& t = *impl_->tables_[table_id];
  s.pushed = t.pushed.load(std::memory_order_relaxed);
  s.dropped = t.dropped.load(std::memory_order_relaxed);
  s.rejected = t.rejected.load(std::memory_order_relaxed);
  s.written = t.written.load(std::memory_order_relaxed);
  s.flushed = t.flushed.load(std::memory_order_relaxed);
  return s;
}

std::uint64_t RunLogWriter::dropped_rows() const noexcept {
  std::uint64_t n = 0;
  if (!impl_) return n;
  for (const auto& t : impl_->tables_) {
    n += t->dropped.load(std::memory_order_relaxed) + t->rejected.load(std::memory_order_relaxed);
  }
  return n;
}

std::string RunLogWriter::failure() const { return impl_ ? impl_->failure() : std::string(); }

void RunLogWriter::flush() { require(impl_).flush(); }

void RunLogWriter::close(const RunEnd& end) { require(impl_).close(end); }

bool RunLogWriter::closed() const noexcept { return !impl_ || impl_->closed_; }

}  // namespace drivecal::runlog
