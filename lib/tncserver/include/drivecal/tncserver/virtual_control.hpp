#pragma once
// The state all sessions of the virtual iTNC share (docs/lsv2.md, "virtual-tnc server"): its
// identity, the PLC, the file system, the machine parameters and the machine. The objects are
// owned elsewhere (VirtualTnc); VirtualControl only ties them together.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "drivecal/lsv2/system.hpp"
#include "drivecal/lsv2/version.hpp"
#include "drivecal/tncserver/file_system.hpp"
#include "drivecal/tncserver/machine_link.hpp"
#include "drivecal/tncserver/machine_parameters.hpp"
#include "drivecal/tncserver/oem_plc.hpp"

namespace drivecal::tncserver {

// What R_VR reports. pyLSV2 runs its scope functions only for an "iTNC530" control string.
struct ControlIdentity {
  std::string control = "iTNC530";
  std::string nc_software = "340490 08 SP6";  // matches pyLSV2's NC software pattern
  std::string plc_program = "VTNC_OEM.PLC";
  std::string options = "%0000111100000000";
  std::string id = "340490 08";  // R_VR 5
};

// R_PR of the virtual iTNC: the PLC layout (markers 0.., words 12288.., ...), max block
// length 4096, 10 scope channels; the 124-byte iTNC form.
lsv2::SystemParameters itnc_system_parameters();

// The files a fresh control holds: TNC:\$MDI.H, TNC:\TOOL.T, TNC:\nc_prog\ with the demo ISO
// programs DEMO.I and SWEEPX.I and the conversational program HOLES.H.
void install_default_files(FileSystem& files);

class VirtualControl {
 public:
  VirtualControl(ControlIdentity identity, FileSystem& files, OemPlc& plc,
                 MachineParameters& parameters, MachineLink& machine);

  const ControlIdentity& identity() const noexcept { return identity_; }
  const lsv2::SystemParameters& system_parameters() const noexcept { return system_; }
  FileSystem& files() noexcept { return files_; }
  OemPlc& plc() noexcept { return plc_; }
  MachineParameters& parameters() noexcept { return parameters_; }
  MachineLink& machine() noexcept { return machine_; }

  // Seconds of the steady clock (the PLC watchdog's time base, OemPlc::clock_s()).
  double now_s() const noexcept { return OemPlc::clock_s(); }

  // Keyboard lock (C_LK); informational, keys are accepted either way.
  void set_keyboard_locked(bool locked) noexcept { keyboard_locked_ = locked; }
  bool keyboard_locked() const noexcept { return keyboard_locked_; }

  // True if `path` is the selected program and it is running (cannot be changed then).
  bool file_in_use(const std::string& path) const;

  // Set when the server shuts down; long waits (scope) give up.
  void request_stop() noexcept { stopping_ = true; }
  bool stopping() const noexcept { return stopping_; }

 private:
  ControlIdentity identity_;
  lsv2::SystemParameters system_;
  FileSystem& files_;
  OemPlc& plc_;
  MachineParameters& parameters_;
  MachineLink& machine_;
  std::atomic<bool> keyboard_locked_{false};
  std::atomic<bool> stopping_{false};
};

}  // namespace drivecal::tncserver
