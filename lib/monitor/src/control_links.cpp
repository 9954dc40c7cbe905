#include "drivecal/monitor/control_links.hpp"

#include <algorithm>

#include "drivecal/core/error.hpp"

namespace drivecal::monitor {

const char* to_string(ProgramState state) noexcept {
  switch (state) {
    case ProgramState::kIdle:
      return "idle";
    case ProgramState::kRunning:
      return "running";
    case ProgramState::kFinished:
      return "finished";
    case ProgramState::kStopped:
      return "stopped";
    case ProgramState::kError:
      return "error";
  }
  return "idle";
}

namespace {

lsv2client::ClientOptions client_options(const Lsv2LinkOptions& o, double timeout_s) {
  lsv2client::ClientOptions c;
  c.timeout_s = timeout_s;
  c.connect_timeout_s = o.connect_timeout_s;
  c.passwords = o.passwords;
  return c;
}

}  // namespace

Lsv2ScopeSource::Lsv2ScopeSource(Lsv2LinkOptions options) : options_(std::move(options)) {}
Lsv2ScopeSource::~Lsv2ScopeSource() { close(); }

void Lsv2ScopeSource::open() {
  close();
  // The connect sequence and the channel list take longer than a block: the block deadline is
  // set on the stream only.
  client_.emplace(client_options(options_, std::max(options_.timeout_s, 2.0)));
  client_->connect(options_.host, options_.port);
  const auto channels = client_->scope_channels();
  scope_.emplace(options_.layout, channels);
  lsv2client::ScopeStreamOptions stream_options;
  stream_options.block_timeout_s = options_.block_timeout_s;
  stream_.emplace(client_->open_scope(scope_->signals(), options_.interval_us, stream_options));
  scope_->set_stream_units(stream_->signals());
}

std::size_t Lsv2ScopeSource::next(std::span<RawSample> out, std::uint64_t& lost_samples) {
  if (!stream_) throw IoError("the scope stream is not open", "scope source");
  const lsv2client::ScopeBlock& block = stream_->next_block();
  lost_samples = block.lost_before * block.samples_per_signal;
  const std::size_t n = std::min(out.size(), block.samples_per_signal);
  for (std::size_t k = 0; k < n; ++k) scope_->fill(block, k, out[k]);
  return n;
}

void Lsv2ScopeSource::close() noexcept {
  if (stream_) {
    try {
      stream_->stop();
    } catch (...) {
    }
    stream_.reset();
  }
  if (client_) {
    client_->disconnect();
    client_.reset();
  }
}

double Lsv2ScopeSource::sample_rate_hz() const noexcept {
  return 1e6 / static_cast<double>(options_.interval_us);
}

bool Lsv2ScopeSource::has(MonitorSignal signal) const noexcept {
  return scope_ && scope_->has(signal);
}

const lsv2client::ScopeStreamStats* Lsv2ScopeSource::stream_stats() const noexcept {
  return stream_ ? &stream_->stats() : nullptr;
}

Lsv2ControlLink::Lsv2ControlLink(Lsv2LinkOptions options, acquire::OperatorLink* simulated_operator)
    : options_(std::move(options)), operator_(simulated_operator) {}
Lsv2ControlLink::~Lsv2ControlLink() { disconnect(); }

void Lsv2ControlLink::connect() {
  disconnect();
  lsv2client::Client client(client_options(options_, options_.timeout_s));
  client.connect(options_.host, options_.port);
  writer_.emplace(std::move(client));
}

bool Lsv2ControlLink::connected() const noexcept { return writer_.has_value(); }

void Lsv2ControlLink::write_feed_override(double fraction) {
  if (!writer_) throw IoError("the override link is not connected", "override link");
  writer_->write(lsv2client::Overrides{std::clamp(fraction, 0.0, 1.5), 1.0, 1.0});
}

double Lsv2ControlLink::effective_feed_override() {
  if (!writer_) throw IoError("the override link is not connected", "override link");
  return writer_->client().override_state().feed_centi_percent * 1e-4;
}

ProgramState Lsv2ControlLink::program_state() {
  if (!writer_) throw IoError("the override link is not connected", "override link");
  switch (writer_->client().program_status()) {
    case lsv2::ProgramStatus::kStarted:
      return ProgramState::kRunning;
    case lsv2::ProgramStatus::kFinished:
      return ProgramState::kFinished;
    case lsv2::ProgramStatus::kStopped:
    case lsv2::ProgramStatus::kCancelled:
    case lsv2::ProgramStatus::kInterrupted:
      return ProgramState::kStopped;
    case lsv2::ProgramStatus::kError:
      return ProgramState::kError;
    case lsv2::ProgramStatus::kErrorCleared:
    case lsv2::ProgramStatus::kIdle:
    case lsv2::ProgramStatus::kUndefined:
      return ProgramState::kIdle;
  }
  return ProgramState::kIdle;
}

void Lsv2ControlLink::nc_stop() {
  if (operator_ != nullptr) {
    operator_->command("stop");
    return;
  }
  // A real control: LSV-2 has no NC-stop telegram. The documented path (docs/monitor.md,
  // "Reactions") is a feed hold through the override word, which the OEM PLC can map to NC stop.
  write_feed_override(0.0);
}

void Lsv2ControlLink::disconnect() noexcept {
  if (writer_) {
    writer_->client().disconnect();
    writer_.reset();
  }
}

}  // namespace drivecal::monitor
