#include "monitor_fixture.hpp"

#include <cmath>
#include <numbers>

#include "drivecal/profile/profile_io.hpp"
#include "synthetic_process.hpp"

namespace drivecal::monitor::testing {

profile::Profile three_axis_profile() {
  profile::Profile p = profile::read_profile_file(std::string(DRIVECAL_SOURCE_DIR) +
                                                  "/tests/profile/data/contract_example.json");
  const profile::AxisProfile x = p.axis("X");
  p.axes["Y"] = x;
  p.axes["Z"] = x;
  return p;
}

std::vector<lsv2::ChannelDescription> virtual_tnc_channels(bool without_optional) {
  using lsv2::ChannelType;
  std::vector<lsv2::ChannelDescription> out;
  const auto add = [&](std::uint16_t n, const char* name, ChannelType type,
                       std::vector<std::string> labels) {
    lsv2::ChannelDescription d;
    d.channel = n;
    d.min_interval_us = 100;
    d.type = type;
    d.name = name;
    d.labels = std::move(labels);
    out.push_back(std::move(d));
  };
  const std::vector<std::string> five = {"X", "Y", "Z", "-", "S"};
  add(0, "s ist", ChannelType::kAxes,
      without_optional ? std::vector<std::string>{"X", "Y", "Z"} : five);
  add(1, "s soll", ChannelType::kAxes, {"X", "Y", "Z"});
  add(2, "v ist", ChannelType::kAxes, five);
  add(3, "n ist", ChannelType::kAxes, five);
  add(4, "I nom", ChannelType::kAxes, five);
  add(5, "I ist", ChannelType::kAxes, five);
  add(6, "F hammer", ChannelType::kSingle, {});
  add(7, "PLC", ChannelType::kPlc,
      {"M", "T", "C", "I", "O", "B", "W", "D", "IB", "IW", "ID", "OB", "OW", "OD"});
  if (!without_optional) {
    add(8, "F dyn", ChannelType::kAxes, {"X", "Y", "Z"});
    add(9, "M cut", ChannelType::kSingle, {});
  }
  return out;
}

RawSample synthetic_sample(const process::ProcessData& data, double t_s, double override_fraction,
                           const profile::Profile& profile) {
  const NominalPoint p = nominal_point(data, t_s * override_fraction);
  RawSample s;
  s.t_s = t_s;
  s.block_number = p.block_number;
  for (int a = 0; a < 3; ++a) s.position_m[static_cast<std::size_t>(a)] = p.position_m[a];
  const auto& b = data.blocks[p.block_index];
  const Eigen::Vector3d dir = (b.end_m - b.start_m).norm() > 0
                                  ? Eigen::Vector3d((b.end_m - b.start_m).normalized())
                                  : Eigen::Vector3d::Zero();
  const char* names[3] = {"X", "Y", "Z"};
  for (int a = 0; a < 3; ++a) {
    const profile::AxisProfile& ax = profile.axis(names[a]);
    const double v_m_per_s = b.feed_m_per_s * override_fraction * dir[a];
    const double omega = v_m_per_s * 2.0 * std::numbers::pi / (ax.screw_lead_mm * 1e-3);
    s.velocity_rad_per_s[static_cast<std::size_t>(a)] = omega;
    // Steady friction T_ss = g(v) sgn(v) + σ2 v (L4) as the motor torque.
    const auto& f = ax.friction;
    const double g = f.coulomb_Nm + (f.static_Nm - f.coulomb_Nm) *
                                        std::exp(-std::pow(omega / f.stribeck_velocity_rad_s, 2));
    const double torque = (omega > 0 ? g : omega < 0 ? -g : 0.0) + f.viscous_Nms_per_rad * omega;
    s.current_A[static_cast<std::size_t>(a)] = torque / ax.torque_constant_Nm_per_A;
  }
  s.spindle_speed_rad_per_s = b.spindle_speed_rad_per_s;
  s.spindle_current_A = 1.0;
  s.has_spindle_angle = true;
  s.spindle_angle_rad = std::fmod(b.spindle_speed_rad_per_s * t_s, 2.0 * std::numbers::pi);
  return s;
}

}  // namespace drivecal::monitor::testing
