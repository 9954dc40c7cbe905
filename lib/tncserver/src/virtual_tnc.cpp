#include "drivecal/tncserver/virtual_tnc.hpp"

#include <algorithm>

#include "drivecal/core/error.hpp"
#include "log.hpp"

namespace drivecal::tncserver {

void VirtualTncOptions::validate() const {
  TcpServerOptions tcp;
  tcp.bind_address = bind_address;
  tcp.max_connections = max_connections;
  tcp.idle_timeout_s = idle_timeout_s;
  tcp.validate();
  if (lsv2_port != 0 && lsv2_port == operator_port) {
    throw InputError("the LSV-2 and operator ports must differ", "operator-port");
  }
  simulation.validate();
  session.validate();
  files.validate();
}

std::vector<MachineParameter> machine_parameters_for(const sim::MachineDefinition& machine) {
  std::vector<MachineParameter> p;
  auto num = [](double v) { return format_parameter_number(v); };
  for (std::size_t a = 0; a < machine.axes.size(); ++a) {
    const sim::AxisDefinition& ax = machine.axes[a];
    const std::string i = std::to_string(a);
    const std::string& name = ax.name;
    p.push_back({"1054." + i, num(ax.datasheet.screw_lead_mm),
                 "linear distance of one motor revolution [mm], axis " + name, false});
    p.push_back({"910." + i, num(ax.limits.travel_max_mm),
                 "positive software limit switch [mm], axis " + name, false});
    p.push_back({"920." + i, num(ax.limits.travel_min_mm),
                 "negative software limit switch [mm], axis " + name, false});
    p.push_back({"1010." + i, num(ax.limits.max_velocity_mm_per_min),
                 "rapid traverse [mm/min], axis " + name, false});
    p.push_back({"1060." + i, num(ax.limits.max_acceleration_mm_per_s2 / 1000.0),
                 "acceleration [m/s^2], axis " + name, false});
    const std::string prefix = "drivecal." + name + ".";
    p.push_back({prefix + "torque_constant_Nm_per_A", num(ax.datasheet.torque_constant_Nm_per_A),
                 "motor torque constant K_t from the datasheet [N m/A]", false});
    p.push_back({prefix + "screw_lead_mm", num(ax.datasheet.screw_lead_mm),
                 "ball screw lead from the datasheet [mm]", false});
    p.push_back({prefix + "efficiency", num(ax.datasheet.efficiency),
                 "drive efficiency from the datasheet", false});
    p.push_back(
        {prefix + "max_feed_mm_per_min",
         num(std::min(machine.interpolator.max_feed_mm_per_min, ax.limits.max_velocity_mm_per_min)),
         "highest programmable feed of the axis [mm/min] (F is clamped to it)", false});
    p.push_back({prefix + "encoder_counts_per_rev",
                 num(static_cast<double>(ax.encoder.counts_per_rev)),
                 "motor encoder counts per revolution", false});
  }
  p.push_back({"7230.0", "0", "dialog language (0 = English)", false});
  p.push_back({"7210", "0", "programming station (0 = machine)", false});
  p.push_back({"drivecal.hammer.sensor_full_scale_N", num(machine.hammer.sensor_full_scale_N),
               "full scale of the hammer's force sensor at the analog input [N]", false});
  p.push_back({"drivecal.spindle.max_speed_rpm", num(machine.spindle.max_speed_rpm),
               "spindle speed limit [rev/min]", false});
  p.push_back({"drivecal.scope.base_interval_us", num(kScopeBaseIntervalUs),
               "sampling interval of the scope ring [us]", true});
  return p;
}

VirtualTnc::VirtualTnc(const sim::MachineDefinition& machine, VirtualTncOptions options)
    : options_(std::move(options)) {
  options_.validate();
  plc_ = std::make_unique<OemPlc>(itnc_system_parameters());
  files_ = std::make_unique<FileSystem>(options_.files);
  install_default_files(*files_);
  parameters_ = std::make_unique<MachineParameters>(machine_parameters_for(machine));
  runner_ = std::make_unique<SimulationRunner>(machine, *plc_, options_.simulation);
  if (options_.job) runner_->set_up_job(*options_.job);
  control_ =
      std::make_unique<VirtualControl>(ControlIdentity{}, *files_, *plc_, *parameters_, *runner_);
  TcpServerOptions tcp;
  tcp.bind_address = options_.bind_address;
  tcp.max_connections = options_.max_connections;
  tcp.idle_timeout_s = options_.idle_timeout_s;
  TcpServerOptions lsv2_tcp = tcp;
  lsv2_tcp.port = options_.lsv2_port;
  TcpServerOptions operator_tcp = tcp;
  operator_tcp.port = options_.operator_port;
  lsv2_ = std::make_unique<Lsv2Server>(*control_, lsv2_tcp, options_.session);
  operator_ = std::make_unique<OperatorServer>(*control_, operator_tcp);
}

VirtualTnc::~VirtualTnc() { stop(); }

void VirtualTnc::start() {
  if (started_) return;
  runner_->start();
  try {
    lsv2_->start();
    operator_->start();
  } catch (...) {
    stop();
    throw;
  }
  started_ = true;
  log_line(LogLevel::kInfo, "listening: " + ready_line());
}

void VirtualTnc::stop() noexcept {
  if (control_) control_->request_stop();
  if (operator_) operator_->stop();
  if (lsv2_) lsv2_->stop();
  if (runner_) runner_->stop();
  started_ = false;
}

std::string VirtualTnc::ready_line() const {
  return "virtual-tnc ready lsv2=" + options_.bind_address + ":" + std::to_string(lsv2_port()) +
         " operator=" + options_.bind_address + ":" + std::to_string(operator_port());
}

}  // namespace drivecal::tncserver
