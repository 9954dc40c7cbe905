#pragma once
// The whole virtual iTNC 530 of the `virtual-tnc` executable (docs/virtual-tnc.md, "LSV-2
// server and operator control"): the simulation thread, the OEM PLC, the file system, the
// machine parameters, the LSV-2 port and the operator port.
//
//   VirtualTnc tnc(sim::default_machine(), options);
//   tnc.start();                       // binds both ports, starts the simulation
//   std::puts(tnc.ready_line().c_str());
//   ...                                // until SIGINT/SIGTERM
//   tnc.stop();

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivecal/sim/cutting_job.hpp"
#include "drivecal/sim/machine_definition.hpp"
#include "drivecal/tncserver/file_system.hpp"
#include "drivecal/tncserver/lsv2_server.hpp"
#include "drivecal/tncserver/machine_parameters.hpp"
#include "drivecal/tncserver/oem_plc.hpp"
#include "drivecal/tncserver/operator_server.hpp"
#include "drivecal/tncserver/simulation_runner.hpp"
#include "drivecal/tncserver/virtual_control.hpp"

namespace drivecal::tncserver {

struct VirtualTncOptions {
  std::string bind_address = "127.0.0.1";  // both ports; loopback unless told otherwise
  std::uint16_t lsv2_port = 19000;         // 0: any free port
  std::uint16_t operator_port = 19001;     // 0: any free port
  std::size_t max_connections = 16;        // per port
  double idle_timeout_s = 600.0;           // an idle connection is closed after this
  SimulationOptions simulation;
  SessionOptions session;
  FileSystemLimits files;
  std::optional<sim::CuttingJob> job;  // set up before the simulation starts (--job)
  void validate() const;               // throws InputError naming the field
};

// The machine parameters R_MC reads (docs/lsv2.md, "Machine parameters"): iTNC-style
// MP1054.a screw lead, MP910.a / MP920.a travel limits, MP1010.a rapid traverse, MP1060.a
// acceleration, MP7230.0 dialog language, and drivecal's datasheet values
// drivecal.<AXIS>.torque_constant_Nm_per_A / screw_lead_mm / efficiency /
// encoder_counts_per_rev, drivecal.hammer.sensor_full_scale_N, drivecal.spindle.max_speed_rpm,
// drivecal.scope.base_interval_us.
std::vector<MachineParameter> machine_parameters_for(const sim::MachineDefinition& machine);

class VirtualTnc {
 public:
  VirtualTnc(const sim::MachineDefinition& machine, VirtualTncOptions options);
  ~VirtualTnc();
  VirtualTnc(const VirtualTnc&) = delete;
  VirtualTnc& operator=(const VirtualTnc&) = delete;

  // Binds both ports (IoError if one is taken) and starts the simulation.
  void start();
  // Closes the ports, ends every connection and stops the simulation. Idempotent.
  void stop() noexcept;

  std::uint16_t lsv2_port() const noexcept { return lsv2_->port(); }
  std::uint16_t operator_port() const noexcept { return operator_->port(); }
  // "virtual-tnc ready lsv2=ADDRESS:PORT operator=ADDRESS:PORT"
  std::string ready_line() const;

  VirtualControl& control() noexcept { return *control_; }
  SimulationRunner& simulation() noexcept { return *runner_; }

 private:
  VirtualTncOptions options_;
  std::unique_ptr<OemPlc> plc_;
  std::unique_ptr<FileSystem> files_;
  std::unique_ptr<MachineParameters> parameters_;
  std::unique_ptr<SimulationRunner> runner_;
  std::unique_ptr<VirtualControl> control_;
  std::unique_ptr<Lsv2Server> lsv2_;
  std::unique_ptr<OperatorServer> operator_;
  bool started_ = false;
};

}  // namespace drivecal::tncserver
