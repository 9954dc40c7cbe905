#pragma once
// The monitor's two links to the control (docs/monitor.md, "Threads and links"), as interfaces so
// that the session can be tested with simulated links, and their LSV-2 implementations:
//
//   ScopeSource   the receiver thread's link: a Client of its own streaming the scope
//   ControlLink   the control stage's link: a second Client with PLCDEBUG login writing the
//                 override words (lsv2client::OverrideWriter) and reading back the override in
//                 effect (R_RI 25) and the program status (R_RI 26); NC stop through the
//                 simulated operator for a local virtual-tnc (a real control: see the docs).
//
// Every call may throw (drivecal::Error: IoError, TimeoutError, ProtocolError): the session
// catches it, reports the loss and reconnects.

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "drivecal/acquire/operator_link.hpp"
#include "drivecal/acquire/scope_layout.hpp"
#include "drivecal/lsv2client/client.hpp"
#include "drivecal/lsv2client/override_writer.hpp"
#include "drivecal/monitor/monitor_scope.hpp"

namespace drivecal::monitor {

class ScopeSource {
 public:
  virtual ~ScopeSource() = default;
  // (Re)connects and starts the stream. Throws on failure.
  virtual void open() = 0;
  // Waits for the next block and writes its samples into `out` (t_s and after_gap are the
  // caller's); returns how many (≤ out.size()). `lost_samples`: samples the control says are
  // missing before this block. Throws when the stream or the link is lost.
  virtual std::size_t next(std::span<RawSample> out, std::uint64_t& lost_samples) = 0;
  // Ends the stream and the connection. Never throws.
  virtual void close() noexcept = 0;
  virtual double sample_rate_hz() const noexcept = 0;
  // Whether the stream carries the optional signals (known after open()).
  virtual bool has(MonitorSignal signal) const noexcept = 0;
};

enum class ProgramState : std::uint8_t {
  kIdle,  // nothing running (not started yet)
  kRunning,
  kFinished,  // ended normally (M30)
  kStopped,   // stopped / cancelled / interrupted
  kError,     // NC error
};
const char* to_string(ProgramState state) noexcept;

class ControlLink {
 public:
  virtual ~ControlLink() = default;
  virtual void connect() = 0;
  virtual bool connected() const noexcept = 0;
  // Feed override fraction (spindle and rapid 100 %), refreshing the PLC's watchdog.
  virtual void write_feed_override(double fraction) = 0;
  // The feed override in effect (PLC × panel), fraction.
  virtual double effective_feed_override() = 0;
  virtual ProgramState program_state() = 0;
  // NC stop (the reaction of the limits table). Throws if there is no path.
  virtual void nc_stop() = 0;
  virtual void disconnect() noexcept = 0;
};

struct Lsv2LinkOptions {
  std::string host = "127.0.0.1";
  std::uint16_t port = 19000;
  std::uint32_t interval_us = 100;  // scope interval (100 µs = 10 kHz)
  acquire::ScopeLayout layout = default_monitor_scope_layout();
  double timeout_s = 0.5;  // per exchange (override link)
  double connect_timeout_s = 1.0;
  double block_timeout_s = 0.05;  // a scope block later than this means the stream is lost
  std::map<std::string, std::string> passwords;  // e.g. {"PLCDEBUG", "807667"}
};

class Lsv2ScopeSource final : public ScopeSource {
 public:
  explicit Lsv2ScopeSource(Lsv2LinkOptions options);
  ~Lsv2ScopeSource() override;
  void open() override;
  std::size_t next(std::span<RawSample> out, std::uint64_t& lost_samples) override;
  void close() noexcept override;
  double sample_rate_hz() const noexcept override;
  bool has(MonitorSignal signal) const noexcept override;
  const lsv2client::ScopeStreamStats* stream_stats() const noexcept;

 private:
  Lsv2LinkOptions options_;
  std::optional<lsv2client::Client> client_;
  std::optional<MonitorScope> scope_;
  std::optional<lsv2client::ScopeStream> stream_;
};

class Lsv2ControlLink final : public ControlLink {
 public:
  // `simulated_operator` (may be null): the local virtual-tnc's operator port, for NC stop.
  Lsv2ControlLink(Lsv2LinkOptions options, acquire::OperatorLink* simulated_operator);
  ~Lsv2ControlLink() override;
  void connect() override;
  bool connected() const noexcept override;
  void write_feed_override(double fraction) override;
  double effective_feed_override() override;
  ProgramState program_state() override;
  void nc_stop() override;
  void disconnect() noexcept override;

 private:
  Lsv2LinkOptions options_;
  acquire::OperatorLink* operator_;
  std::optional<lsv2client::OverrideWriter> writer_;
};

}  // namespace drivecal::monitor
