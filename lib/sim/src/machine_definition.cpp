#include "drivecal/sim/machine_definition.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "drivecal/core/error.hpp"
#include "drivecal/core/json_fields.hpp"
#include "drivecal/physics/drive.hpp"
#include "drivecal/profile/profile_io.hpp"
#include "drivecal/sim/axis_model.hpp"
#include "drivecal/sim/random_source.hpp"

namespace drivecal::sim {
namespace {

constexpr const char* kFormat = "drivecal-machine";
constexpr int kFormatVersion = 1;
constexpr double kHuge = std::numeric_limits<double>::max();
// Rates must divide each other to this relative precision.
constexpr double kRateRatioTolerance = 1e-9;

using nlohmann::json;

// JsonFields with the range checks the definition needs and messages that say what is wrong.
class Reader {
 public:
  explicit Reader(const JsonFields& fields) : f_(fields) {}

  const JsonFields& fields() const { return f_; }
  std::string where(const std::string& key) const {
    return f_.source() + ": field '" + f_.field(key) + "'";
  }
  [[noreturn]] void fail(const std::string& key, const std::string& what,
                         const std::string& hint = {}) const {
    throw InputError(what, where(key), hint);
  }

  double any(const std::string& key, double fallback) const {
    return f_.number_or(key, fallback, -kHuge, kHuge);
  }
  double positive(const std::string& key, double fallback, double max = kHuge) const {
    const double x = any(key, fallback);
    if (!(x > 0.0)) fail(key, "must be positive, found " + text(x));
    if (x > max) fail(key, "must be at most " + text(max) + ", found " + text(x));
    return x;
  }
  double non_negative(const std::string& key, double fallback, double max = kHuge) const {
    const double x = any(key, fallback);
    if (x < 0.0) fail(key, "must not be negative, found " + text(x));
    if (x > max) fail(key, "must be at most " + text(max) + ", found " + text(x));
    return x;
  }
  double range(const std::string& key, double fallback, double min, double max) const {
    const double x = any(key, fallback);
    if (x < min || x > max) {
      fail(key, "must lie in [" + text(min) + ", " + text(max) + "], found " + text(x));
    }
    return x;
  }
  bool boolean(const std::string& key, bool fallback) const { return f_.boolean_or(key, fallback); }
  std::optional<Reader> object(const std::string& key) const {
    auto sub = f_.object_if(key);
    if (!sub) return std::nullopt;
    return Reader(*sub);
  }
  void known(const std::vector<std::string>& keys) const { f_.reject_unknown(keys); }

  static std::string text(double x) {
    std::ostringstream out;
    out << x;
    return out.str();
  }

 private:
  JsonFields f_;
};

// --- writing -------------------------------------------------------------------------------

json motor_json(const MotorDefinition& m) {
  return {{"torque_constant_Nm_per_A", m.torque_constant_Nm_per_A},
          {"resistance_ohm", m.resistance_ohm},
          {"inductance_H", m.inductance_H},
          {"rotor_inertia_kgm2", m.rotor_inertia_kgm2},
          {"voltage_limit_V", m.voltage_limit_V},
          {"torque_limit_Nm", m.torque_limit_Nm}};
}
json current_sensor_json(const CurrentSensorDefinition& c) {
  return {{"noise_std_A", c.noise_std_A}, {"lsb_A", c.lsb_A}};
}
json current_controller_json(const CurrentControllerDefinition& c) {
  return {{"p_gain_V_per_A", c.p_gain_V_per_A},
          {"integral_gain_V_per_A_s", c.integral_gain_V_per_A_s}};
}
json velocity_controller_json(const VelocityControllerDefinition& c) {
  return {{"p_gain_A_s_per_rad", c.p_gain_A_s_per_rad},
          {"integral_gain_A_per_rad", c.integral_gain_A_per_rad},
          {"filter_hz", c.filter_hz}};
}
const char* shape_name(PulseShape s) { return s == PulseShape::kHertz ? "hertz" : "half_sine"; }

json axis_json(const AxisDefinition& a) {
  json j;
  j["datasheet"] = {{"torque_constant_Nm_per_A", a.datasheet.torque_constant_Nm_per_A},
                    {"screw_lead_mm", a.datasheet.screw_lead_mm},
                    {"efficiency", a.datasheet.efficiency}};
  j["motor"] = motor_json(a.motor);
  j["coupling"] = {{"motor_hub_inertia_kgm2", a.coupling.motor_hub_inertia_kgm2},
                   {"screw_hub_inertia_kgm2", a.coupling.screw_hub_inertia_kgm2},
                   {"torsional_stiffness_Nm_per_rad", a.coupling.torsional_stiffness_Nm_per_rad},
                   {"torsional_damping_Nms_per_rad", a.coupling.torsional_damping_Nms_per_rad}};
  j["screw"] = {{"lead_mm", a.screw.lead_mm},
                {"efficiency", a.screw.efficiency},
                {"inertia_kgm2", a.screw.inertia_kgm2},
                {"axial_stiffness_N_per_m", a.screw.axial_stiffness_N_per_m},
                {"axial_damping_Ns_per_m", a.screw.axial_damping_Ns_per_m}};
  j["table"] = {{"mass_kg", a.table.mass_kg}, {"constant_force_N", a.table.constant_force_N}};
  j["structure"] = {{"frame_mass_kg", a.structure.frame_mass_kg},
                    {"frame_stiffness_N_per_m", a.structure.frame_stiffness_N_per_m},
                    {"frame_damping_Ns_per_m", a.structure.frame_damping_Ns_per_m},
                    {"base_mass_kg", a.structure.base_mass_kg},
                    {"mount_stiffness_N_per_m", a.structure.mount_stiffness_N_per_m},
                    {"mount_damping_Ns_per_m", a.structure.mount_damping_Ns_per_m}};
  j["friction"] = json(profile::friction_to_json(a.friction.positive));
  if (a.friction.direction_dependent()) {
    const auto& n = a.friction.negative;
    j["friction_negative"] = {{"coulomb_Nm", n.coulomb_Nm},
                              {"static_Nm", n.static_Nm},
                              {"stribeck_velocity_rad_s", n.stribeck_velocity_rad_s},
                              {"viscous_Nms_per_rad", n.viscous_Nms_per_rad}};
  }
  j["encoder"] = {{"counts_per_rev", a.encoder.counts_per_rev}};
  j["current_sensor"] = current_sensor_json(a.current_sensor);
  j["current_controller"] = current_controller_json(a.current_controller);
  j["velocity_controller"] = velocity_controller_json(a.velocity_controller);
  j["position_controller"] = {
      {"kv_per_s", a.position_controller.kv_per_s},
      {"velocity_feedforward", a.position_controller.velocity_feedforward},
      {"following_error_limit_mm", a.position_controller.following_error_limit_mm}};
  j["limits"] = {{"travel_min_mm", a.limits.travel_min_mm},
                 {"travel_max_mm", a.limits.travel_max_mm},
                 {"home_mm", a.limits.home_mm},
                 {"max_velocity_mm_per_min", a.limits.max_velocity_mm_per_min},
                 {"max_acceleration_mm_per_s2", a.limits.max_acceleration_mm_per_s2},
                 {"jerk_filter_time_s", a.limits.jerk_filter_time_s}};
  return j;
}

// --- reading -------------------------------------------------------------------------------

physics::LuGreParameters read_lugre(const Reader& r, physics::LuGreParameters p,
                                    bool dynamic_fields) {
  if (dynamic_fields) {
    r.known({"coulomb_Nm", "static_Nm", "stribeck_velocity_rad_s", "viscous_Nms_per_rad",
             "sigma0_Nm_per_rad", "sigma1_Nms_per_rad"});
  } else {
    r.known({"coulomb_Nm", "static_Nm", "stribeck_velocity_rad_s", "viscous_Nms_per_rad"});
  }
  p.coulomb_Nm = r.positive("coulomb_Nm", p.coulomb_Nm);
  p.static_Nm = r.positive("static_Nm", p.static_Nm);
  if (p.static_Nm < p.coulomb_Nm) {
    r.fail("static_Nm",
           "static friction " + Reader::text(p.static_Nm) + " N·m is below the Coulomb friction " +
               Reader::text(p.coulomb_Nm),
           "the Stribeck curve falls from T_S at standstill to T_C: use static_Nm >= coulomb_Nm");
  }
  p.stribeck_velocity_rad_s = r.positive("stribeck_velocity_rad_s", p.stribeck_velocity_rad_s);
  p.viscous_Nms_per_rad = r.non_negative("viscous_Nms_per_rad", p.viscous_Nms_per_rad);
  if (dynamic_fields) {
    p.sigma0_Nm_per_rad = r.positive("sigma0_Nm_per_rad", p.sigma0_Nm_per_rad);
    p.sigma1_Nms_per_rad = r.non_negative("sigma1_Nms_per_rad", p.sigma1_Nms_per_rad);
  }
  return p;
}

MotorDefinition read_motor(const Reader& r, MotorDefinition m) {
  r.known({"torque_constant_Nm_per_A", "resistance_ohm", "inductance_H", "rotor_inertia_kgm2",
           "voltage_limit_V", "torque_limit_Nm"});
  m.torque_constant_Nm_per_A = r.positive("torque_constant_Nm_per_A", m.torque_constant_Nm_per_A);
  m.resistance_ohm = r.positive("resistance_ohm", m.resistance_ohm);
  m.inductance_H = r.positive("inductance_H", m.inductance_H);
  m.rotor_inertia_kgm2 = r.positive("rotor_inertia_kgm2", m.rotor_inertia_kgm2);
  m.voltage_limit_V = r.positive("voltage_limit_V", m.voltage_limit_V);
  m.torque_limit_Nm = r.positive("torque_limit_Nm", m.torque_limit_Nm);
  return m;
}

EncoderDefinition read_encoder(const Reader& r, EncoderDefinition e) {
  r.known({"counts_per_rev"});
  e.counts_per_rev = r.fields().integer_or("counts_per_rev", e.counts_per_rev, 4, 1LL << 40);
  return e;
}

CurrentSensorDefinition read_current_sensor(const Reader& r, CurrentSensorDefinition c) {
  r.known({"noise_std_A", "lsb_A"});
  c.noise_std_A = r.non_negative("noise_std_A", c.noise_std_A);
  c.lsb_A = r.positive("lsb_A", c.lsb_A);
  return c;
}

CurrentControllerDefinition read_current_controller(const Reader& r,
                                                    CurrentControllerDefinition c) {
  r.known({"p_gain_V_per_A", "integral_gain_V_per_A_s"});
  c.p_gain_V_per_A = r.positive("p_gain_V_per_A", c.p_gain_V_per_A);
  c.integral_gain_V_per_A_s = r.non_negative("integral_gain_V_per_A_s", c.integral_gain_V_per_A_s);
  return c;
}

VelocityControllerDefinition read_velocity_controller(const Reader& r,
                                                      VelocityControllerDefinition c,
                                                      double loop_rate_hz) {
  r.known({"p_gain_A_s_per_rad", "integral_gain_A_per_rad", "filter_hz"});
  c.p_gain_A_s_per_rad = r.positive("p_gain_A_s_per_rad", c.p_gain_A_s_per_rad);
  c.integral_gain_A_per_rad = r.non_negative("integral_gain_A_per_rad", c.integral_gain_A_per_rad);
  c.filter_hz = r.positive("filter_hz", c.filter_hz);
  if (c.filter_hz >= 0.5 * loop_rate_hz) {
    r.fail("filter_hz",
           "velocity filter cut-off " + Reader::text(c.filter_hz) +
               " Hz is not below half the velocity loop rate " + Reader::text(loop_rate_hz),
           "lower filter_hz or raise control.velocity_loop_rate_hz");
  }
  return c;
}

AxisDefinition read_axis(const Reader& r, AxisDefinition a, double velocity_rate_hz) {
  r.known({"datasheet", "motor", "coupling", "screw", "table", "structure", "friction",
           "friction_negative", "encoder", "current_sensor", "current_controller",
           "velocity_controller", "position_controller", "limits"});
  if (auto d = r.object("datasheet")) {
    d->known({"torque_constant_Nm_per_A", "screw_lead_mm", "efficiency"});
    a.datasheet.torque_constant_Nm_per_A =
        d->positive("torque_constant_Nm_per_A", a.datasheet.torque_constant_Nm_per_A);
    a.datasheet.screw_lead_mm = d->positive("screw_lead_mm", a.datasheet.screw_lead_mm);
    a.datasheet.efficiency = d->positive("efficiency", a.datasheet.efficiency, 1.0);
  }
  if (auto m = r.object("motor")) a.motor = read_motor(*m, a.motor);
  if (auto c = r.object("coupling")) {
    c->known({"motor_hub_inertia_kgm2", "screw_hub_inertia_kgm2", "torsional_stiffness_Nm_per_rad",
              "torsional_damping_Nms_per_rad"});
    auto& k = a.coupling;
    k.motor_hub_inertia_kgm2 = c->non_negative("motor_hub_inertia_kgm2", k.motor_hub_inertia_kgm2);
    k.screw_hub_inertia_kgm2 = c->non_negative("screw_hub_inertia_kgm2", k.screw_hub_inertia_kgm2);
    k.torsional_stiffness_Nm_per_rad =
        c->positive("torsional_stiffness_Nm_per_rad", k.torsional_stiffness_Nm_per_rad);
    k.torsional_damping_Nms_per_rad =
        c->non_negative("torsional_damping_Nms_per_rad", k.torsional_damping_Nms_per_rad);
  }
  if (auto s = r.object("screw")) {
    s->known({"lead_mm", "efficiency", "inertia_kgm2", "axial_stiffness_N_per_m",
              "axial_damping_Ns_per_m"});
    a.screw.lead_mm = s->positive("lead_mm", a.screw.lead_mm);
    a.screw.efficiency = s->positive("efficiency", a.screw.efficiency, 1.0);
    a.screw.inertia_kgm2 = s->positive("inertia_kgm2", a.screw.inertia_kgm2);
    a.screw.axial_stiffness_N_per_m =
        s->positive("axial_stiffness_N_per_m", a.screw.axial_stiffness_N_per_m);
    a.screw.axial_damping_Ns_per_m =
        s->non_negative("axial_damping_Ns_per_m", a.screw.axial_damping_Ns_per_m);
  }
  if (auto t = r.object("table")) {
    t->known({"mass_kg", "constant_force_N"});
    a.table.mass_kg = t->positive("mass_kg", a.table.mass_kg);
    a.table.constant_force_N = t->any("constant_force_N", a.table.constant_force_N);
  }
  if (auto s = r.object("structure")) {
    s->known({"frame_mass_kg", "frame_stiffness_N_per_m", "frame_damping_Ns_per_m", "base_mass_kg",
              "mount_stiffness_N_per_m", "mount_damping_Ns_per_m"});
    auto& k = a.structure;
    k.frame_mass_kg = s->positive("frame_mass_kg", k.frame_mass_kg);
    k.frame_stiffness_N_per_m = s->positive("frame_stiffness_N_per_m", k.frame_stiffness_N_per_m);
    k.frame_damping_Ns_per_m = s->non_negative("frame_damping_Ns_per_m", k.frame_damping_Ns_per_m);
    k.base_mass_kg = s->positive("base_mass_kg", k.base_mass_kg);
    k.mount_stiffness_N_per_m = s->positive("mount_stiffness_N_per_m", k.mount_stiffness_N_per_m);
    k.mount_damping_Ns_per_m = s->non_negative("mount_damping_Ns_per_m", k.mount_damping_Ns_per_m);
  }
  const bool had_negative = a.friction.direction_dependent();
  if (auto f = r.object("friction"))
    a.friction.positive = read_lugre(*f, a.friction.positive, true);
  // Without "friction_negative" the friction is symmetric (the default's asymmetry is not kept
  // when "friction" is given, so that a file's "friction" alone means what it says).
  physics::LuGreParameters negative =
      (had_negative && !r.fields().has("friction")) ? a.friction.negative : a.friction.positive;
  if (auto f = r.object("friction_negative")) negative = read_lugre(*f, a.friction.positive, false);
  negative.sigma0_Nm_per_rad = a.friction.positive.sigma0_Nm_per_rad;
  negative.sigma1_Nms_per_rad = a.friction.positive.sigma1_Nms_per_rad;
  a.friction.negative = negative;
  if (auto e = r.object("encoder")) a.encoder = read_encoder(*e, a.encoder);
  if (auto c = r.object("current_sensor"))
    a.current_sensor = read_current_sensor(*c, a.current_sensor);
  if (auto c = r.object("current_controller")) {
    a.current_controller = read_current_controller(*c, a.current_controller);
  }
  if (auto c = r.object("velocity_controller")) {
    a.velocity_controller = read_velocity_controller(*c, a.velocity_controller, velocity_rate_hz);
  } else if (a.velocity_controller.filter_hz >= 0.5 * velocity_rate_hz) {
    r.fail("velocity_controller", "velocity filter cut-off is not below half the loop rate");
  }
  if (auto p = r.object("position_controller")) {
    p->known({"kv_per_s", "velocity_feedforward", "following_error_limit_mm"});
    auto& k = a.position_controller;
    k.kv_per_s = p->positive("kv_per_s", k.kv_per_s);
    k.velocity_feedforward = p->range("velocity_feedforward", k.velocity_feedforward, 0.0, 1.5);
    k.following_error_limit_mm =
        p->positive("following_error_limit_mm", k.following_error_limit_mm);
  }
  if (auto l = r.object("limits")) {
    l->known({"travel_min_mm", "travel_max_mm", "home_mm", "max_velocity_mm_per_min",
              "max_acceleration_mm_per_s2", "jerk_filter_time_s"});
    auto& k = a.limits;
    k.travel_min_mm = l->any("travel_min_mm", k.travel_min_mm);
    k.travel_max_mm = l->any("travel_max_mm", k.travel_max_mm);
    if (k.travel_max_mm <= k.travel_min_mm) {
      l->fail("travel_max_mm", "travel_max_mm must exceed travel_min_mm");
    }
    k.home_mm = l->range("home_mm", k.home_mm, k.travel_min_mm, k.travel_max_mm);
    k.max_velocity_mm_per_min = l->positive("max_velocity_mm_per_min", k.max_velocity_mm_per_min);
    k.max_acceleration_mm_per_s2 =
        l->positive("max_acceleration_mm_per_s2", k.max_acceleration_mm_per_s2);
    k.jerk_filter_time_s = l->range("jerk_filter_time_s", k.jerk_filter_time_s, 0.0, 1.0);
  } else if (a.limits.home_mm < a.limits.travel_min_mm ||
             a.limits.home_mm > a.limits.travel_max_mm ||
             a.limits.travel_max_mm <= a.limits.travel_min_mm) {
    r.fail("limits", "home_mm must lie within [travel_min_mm, travel_max_mm]");
  }
  return a;
}

// --- cutting section -----------------------------------------------------------------------

json mode_json(const ToolTipModeDefinition& m) {
  return {{"natural_frequency_hz", m.natural_frequency_hz},
          {"damping_ratio", m.damping_ratio},
          {"stiffness_N_per_m", m.stiffness_N_per_m}};
}

json cutting_json(const CuttingDefinition& c) {
  json j;
  if (c.coefficient_factors) {
    const auto& f = *c.coefficient_factors;
    j["coefficient_factors"] = {{"Ktc", f.Ktc}, {"Krc", f.Krc}, {"Kac", f.Kac},
                                {"Kte", f.Kte}, {"Kre", f.Kre}, {"Kae", f.Kae}};
  }
  j["runout_um"] = c.runout_um;
  if (c.runout_angle_deg) j["runout_angle_deg"] = *c.runout_angle_deg;
  j["wear"] = {{"edge_factor_per_min", c.wear.edge_factor_per_min},
               {"cutting_factor_per_min", c.wear.cutting_factor_per_min}};
  j["tool_tip"] = {
      {"rigid", c.tool_tip.rigid}, {"x", mode_json(c.tool_tip.x)}, {"y", mode_json(c.tool_tip.y)}};
  j["chatter_event"] = {{"stiffness_factor", c.chatter_event.stiffness_factor},
                        {"damping_ratio", c.chatter_event.damping_ratio}};
  j["dynamometer"] = {{"bandwidth_hz", c.dynamometer.bandwidth_hz},
                      {"noise_std_N", c.dynamometer.noise_std_N},
                      {"full_scale_N", c.dynamometer.full_scale_N},
                      {"bits", c.dynamometer.bits}};
  j["engagement"] = {{"max_period_s", c.engagement.max_period_s},
                     {"move_fraction", c.engagement.move_fraction},
                     {"axial_slices", c.engagement.axial_slices}};
  j["min_spindle_rpm"] = c.min_spindle_rpm;
  return j;
}

ToolTipModeDefinition read_mode(const Reader& r, ToolTipModeDefinition m, double step_rate_hz) {
  r.known({"natural_frequency_hz", "damping_ratio", "stiffness_N_per_m"});
  m.natural_frequency_hz = r.positive("natural_frequency_hz", m.natural_frequency_hz);
  if (m.natural_frequency_hz >= 0.1 * step_rate_hz) {
    r.fail("natural_frequency_hz",
           "the tool-tip mode must lie below a tenth of step_rate_hz (" +
               Reader::text(0.1 * step_rate_hz) + " Hz), found " +
               Reader::text(m.natural_frequency_hz),
           "lower the frequency or raise step_rate_hz");
  }
  m.damping_ratio = r.range("damping_ratio", m.damping_ratio, 0.0, 1.0);
  m.stiffness_N_per_m = r.positive("stiffness_N_per_m", m.stiffness_N_per_m);
  return m;
}

CuttingDefinition read_cutting(const Reader& r, CuttingDefinition c, double step_rate_hz) {
  r.known({"coefficient_factors", "runout_um", "runout_angle_deg", "wear", "tool_tip",
           "chatter_event", "dynamometer", "engagement", "min_spindle_rpm"});
  constexpr double kMinFactor = 0.2;  // a true coefficient within 0.2 … 5 × nominal
  constexpr double kMaxFactor = 5.0;
  if (auto f = r.object("coefficient_factors")) {
    f->known({"Ktc", "Krc", "Kac", "Kte", "Kre", "Kae"});
    CoefficientFactors k = c.coefficient_factors.value_or(CoefficientFactors{});
    k.Ktc = f->range("Ktc", k.Ktc, kMinFactor, kMaxFactor);
    k.Krc = f->range("Krc", k.Krc, kMinFactor, kMaxFactor);
    k.Kac = f->range("Kac", k.Kac, kMinFactor, kMaxFactor);
    k.Kte = f->range("Kte", k.Kte, kMinFactor, kMaxFactor);
    k.Kre = f->range("Kre", k.Kre, kMinFactor, kMaxFactor);
    k.Kae = f->range("Kae", k.Kae, kMinFactor, kMaxFactor);
    c.coefficient_factors = k;
  }
  c.runout_um = r.range("runout_um", c.runout_um, 0.0, 1000.0);
  if (r.fields().has("runout_angle_deg")) {
    c.runout_angle_deg =
        r.range("runout_angle_deg", c.runout_angle_deg.value_or(0.0), -360.0, 360.0);
  }
  if (auto w = r.object("wear")) {
    w->known({"edge_factor_per_min", "cutting_factor_per_min"});
    c.wear.edge_factor_per_min =
        w->range("edge_factor_per_min", c.wear.edge_factor_per_min, 0.0, 100.0);
    c.wear.cutting_factor_per_min =
        w->range("cutting_factor_per_min", c.wear.cutting_factor_per_min, 0.0, 100.0);
  }
  if (auto t = r.object("tool_tip")) {
    t->known({"rigid", "x", "y"});
    c.tool_tip.rigid = t->boolean("rigid", c.tool_tip.rigid);
    if (auto m = t->object("x")) c.tool_tip.x = read_mode(*m, c.tool_tip.x, step_rate_hz);
    if (auto m = t->object("y")) c.tool_tip.y = read_mode(*m, c.tool_tip.y, step_rate_hz);
  }
  for (const auto* m : {&c.tool_tip.x, &c.tool_tip.y}) {
    if (m->natural_frequency_hz >= 0.1 * step_rate_hz) {
      r.fail("tool_tip", "the tool-tip mode must lie below a tenth of step_rate_hz");
    }
  }
  if (auto e = r.object("chatter_event")) {
    e->known({"stiffness_factor", "damping_ratio"});
    c.chatter_event.stiffness_factor =
        e->range("stiffness_factor", c.chatter_event.stiffness_factor, 0.001, 1.0);
    c.chatter_event.damping_ratio =
        e->range("damping_ratio", c.chatter_event.damping_ratio, 0.0, 1.0);
  }
  if (auto d = r.object("dynamometer")) {
    d->known({"bandwidth_hz", "noise_std_N", "full_scale_N", "bits"});
    c.dynamometer.bandwidth_hz =
        d->range("bandwidth_hz", c.dynamometer.bandwidth_hz, 0.0, 0.45 * step_rate_hz);
    c.dynamometer.noise_std_N = d->non_negative("noise_std_N", c.dynamometer.noise_std_N);
    c.dynamometer.full_scale_N = d->positive("full_scale_N", c.dynamometer.full_scale_N);
    c.dynamometer.bits =
        static_cast<int>(d->fields().integer_or("bits", c.dynamometer.bits, 8, 24));
  }
  if (auto e = r.object("engagement")) {
    e->known({"max_period_s", "move_fraction", "axial_slices"});
    c.engagement.max_period_s = e->range("max_period_s", c.engagement.max_period_s, 1e-4, 0.1);
    c.engagement.move_fraction = e->range("move_fraction", c.engagement.move_fraction, 0.01, 2.0);
    c.engagement.axial_slices =
        static_cast<int>(e->fields().integer_or("axial_slices", c.engagement.axial_slices, 1, 64));
  }
  c.min_spindle_rpm = r.range("min_spindle_rpm", c.min_spindle_rpm, 10.0, 10000.0);
  return c;
}

}  // namespace

bool FrictionDefinition::direction_dependent() const {
  return positive.coulomb_Nm != negative.coulomb_Nm || positive.static_Nm != negative.static_Nm ||
         positive.stribeck_velocity_rad_s != negative.stribeck_velocity_rad_s ||
         positive.viscous_Nms_per_rad != negative.viscous_Nms_per_rad;
}

double AxisDefinition::equivalent_inertia_kgm2() const {
  const double p = physics::travel_per_radian_m(screw.lead_mm);
  return motor.rotor_inertia_kgm2 + coupling.motor_hub_inertia_kgm2 +
         coupling.screw_hub_inertia_kgm2 + screw.inertia_kgm2 + table.mass_kg * p * p;
}

const HammerTipDefinition* HammerDefinition::find_tip(const std::string& tip_name) const {
  for (const auto& t : tips) {
    if (t.name == tip_name) return &t;
  }
  return nullptr;
}

MachineDefinition default_machine() {
  MachineDefinition m;
  // X: the defaults of AxisDefinition (symmetric friction); modes near 40, 64, 175 Hz.
  AxisDefinition& x = m.axes[0];
  x.name = "X";
  x.motor.voltage_limit_V = 450.0;
  x.limits = {-300.0, 300.0, 0.0, 30000.0, 2500.0, 0.010};

  // Y: heavier (the saddle carries the X table), stiffer frame, direction-dependent friction.
  AxisDefinition& y = m.axes[1];
  y.name = "Y";
  y.motor = {1.2, 0.7, 0.006, 0.0028, 450.0, 30.0};
  y.coupling = {0.0004, 0.0003, 4.0e4, 0.8};
  y.screw = {10.0, 0.9, 0.0016, 2.2e8, 1.8e4};
  y.table = {620.0, 0.0};
  y.structure = {700.0, 1.6e8, 4.0e4, 3000.0, 3.74e8, 6.0e4};
  y.friction.positive = {0.7, 0.95, 1.2, 0.0025, 6000.0, 3.5};
  y.friction.negative = {0.75, 1.0, 1.2, 0.0025, 6000.0, 3.5};
  y.current_sensor = {0.012, 0.005};
  y.current_controller = {37.70, 4398.2};
  y.velocity_controller = {2.4, 240.0, 3000.0};
  y.limits = {-225.0, 225.0, 0.0, 30000.0, 2000.0, 0.010};

  // Z: vertical head on the column, net weight after the counterbalance as a constant load,
  // larger motor, asymmetric friction.
  AxisDefinition& z = m.axes[2];
  z.name = "Z";
  z.datasheet = {1.5, 10.0, 0.9};
  z.motor = {1.5, 1.2, 0.010, 0.0023, 560.0, 30.0};
  z.coupling = {0.0003, 0.0002, 3.5e4, 0.7};
  z.screw = {10.0, 0.9, 0.0009, 1.9e8, 1.6e4};
  z.table = {450.0, 880.0};
  z.structure = {1200.0, 1.1e8, 4.5e4, 3000.0, 3.74e8, 6.0e4};
  z.friction.positive = {0.9, 1.1, 2.0, 0.003, 5000.0, 3.0};
  z.friction.negative = {0.8, 1.05, 2.0, 0.003, 5000.0, 3.0};
  z.current_sensor = {0.012, 0.005};
  z.current_controller = {62.83, 7539.8};
  z.velocity_controller = {1.56, 156.0, 3000.0};
  z.limits = {-400.0, 100.0, 0.0, 24000.0, 2000.0, 0.010};
  return m;
}

json to_json(const MachineDefinition& d) {
  json j;
  j["format"] = kFormat;
  j["format_version"] = kFormatVersion;
  j["name"] = d.name;
  j["step_rate_hz"] = d.step_rate_hz;
  j["seed"] = d.seed;
  j["control"] = {{"velocity_loop_rate_hz", d.control.velocity_loop_rate_hz},
                  {"position_loop_rate_hz", d.control.position_loop_rate_hz}};
  j["interpolator"] = {{"max_feed_mm_per_min", d.interpolator.max_feed_mm_per_min},
                       {"corner_angle_deg", d.interpolator.corner_angle_deg}};
  j["switches"] = {{"friction", d.switches.friction},
                   {"sensor_noise", d.switches.sensor_noise},
                   {"quantisation", d.switches.quantisation}};
  json axes = json::object();
  for (const auto& a : d.axes) axes[a.name] = axis_json(a);
  j["axes"] = axes;
  const auto& s = d.spindle;
  j["spindle"] = {{"motor", motor_json(s.motor)},
                  {"inertia_kgm2", s.inertia_kgm2},
                  {"friction", json(profile::friction_to_json(s.friction))},
                  {"encoder", {{"counts_per_rev", s.encoder.counts_per_rev}}},
                  {"current_sensor", current_sensor_json(s.current_sensor)},
                  {"current_controller", current_controller_json(s.current_controller)},
                  {"speed_controller", velocity_controller_json(s.speed_controller)},
                  {"max_speed_rpm", s.max_speed_rpm},
                  {"max_acceleration_rpm_per_s", s.max_acceleration_rpm_per_s}};
  const auto& h = d.hammer;
  json tips = json::array();
  for (const auto& t : h.tips) {
    tips.push_back(
        {{"name", t.name}, {"pulse_width_s", t.pulse_width_s}, {"shape", shape_name(t.shape)}});
  }
  j["hammer"] = {{"tips", tips},
                 {"tip", h.tip},
                 {"reference_force_N", h.reference_force_N},
                 {"direction", h.direction},
                 {"peak_force_N", h.peak_force_N},
                 {"peak_force_spread", h.peak_force_spread},
                 {"pulse_width_spread", h.pulse_width_spread},
                 {"double_hit_probability", h.double_hit_probability},
                 {"double_hit_delay_min_s", h.double_hit_delay_min_s},
                 {"double_hit_delay_max_s", h.double_hit_delay_max_s},
                 {"double_hit_ratio_min", h.double_hit_ratio_min},
                 {"double_hit_ratio_max", h.double_hit_ratio_max},
                 {"overload_probability", h.overload_probability},
                 {"overload_factor_min", h.overload_factor_min},
                 {"overload_factor_max", h.overload_factor_max},
                 {"sensor_full_scale_N", h.sensor_full_scale_N},
                 {"sensor_noise_std_N", h.sensor_noise_std_N}};
  j["analog_input"] = {{"bits", d.analog_input.bits},
                       {"anti_alias_hz", d.analog_input.anti_alias_hz}};
  j["cutting"] = cutting_json(d.cutting);
  return j;
}

MachineDefinition machine_from_json(const json& document, const std::string& source) {
  const Reader r{JsonFields(document, source)};
  r.known({"format", "format_version", "name", "step_rate_hz", "seed", "control", "interpolator",
           "switches", "axes", "spindle", "hammer", "analog_input", "cutting"});
  const std::string format = r.fields().string_or("format", kFormat);
  if (format != kFormat) {
    r.fail("format", "expected \"" + std::string(kFormat) + "\", found \"" + format + "\"");
  }
  r.fields().integer_or("format_version", kFormatVersion, kFormatVersion, kFormatVersion);

  MachineDefinition d = default_machine();
  d.name = r.fields().string_or("name", d.name);
  d.step_rate_hz = r.range("step_rate_hz", d.step_rate_hz, 20000.0, 1.0e6);
  d.seed = static_cast<std::uint64_t>(r.fields().integer_or(
      "seed", static_cast<long long>(d.seed), 0, std::numeric_limits<long long>::max()));

  if (auto c = r.object("control")) {
    c->known({"velocity_loop_rate_hz", "position_loop_rate_hz"});
    d.control.velocity_loop_rate_hz =
        c->positive("velocity_loop_rate_hz", d.control.velocity_loop_rate_hz);
    d.control.position_loop_rate_hz =
        c->range("position_loop_rate_hz", d.control.position_loop_rate_hz, 1000.0, kHuge);
  }
  const auto divides = [](double fast, double slow) {
    const double ratio = fast / slow;
    return ratio >= 1.0 - kRateRatioTolerance &&
           std::abs(ratio - std::round(ratio)) <= kRateRatioTolerance * ratio;
  };
  if (!divides(d.step_rate_hz, d.control.velocity_loop_rate_hz)) {
    r.fail("control.velocity_loop_rate_hz", "the velocity loop rate must divide step_rate_hz " +
                                                Reader::text(d.step_rate_hz) + " Hz");
  }
  if (!divides(d.control.velocity_loop_rate_hz, d.control.position_loop_rate_hz)) {
    r.fail("control.position_loop_rate_hz",
           "the position loop rate must divide the velocity loop rate");
  }
  if (auto c = r.object("interpolator")) {
    c->known({"max_feed_mm_per_min", "corner_angle_deg"});
    d.interpolator.max_feed_mm_per_min =
        c->positive("max_feed_mm_per_min", d.interpolator.max_feed_mm_per_min);
    d.interpolator.corner_angle_deg =
        c->range("corner_angle_deg", d.interpolator.corner_angle_deg, 0.0, 90.0);
  }
  if (auto c = r.object("switches")) {
    c->known({"friction", "sensor_noise", "quantisation"});
    d.switches.friction = c->boolean("friction", d.switches.friction);
    d.switches.sensor_noise = c->boolean("sensor_noise", d.switches.sensor_noise);
    d.switches.quantisation = c->boolean("quantisation", d.switches.quantisation);
  }
  if (auto axes = r.object("axes")) {
    axes->known({kAxisNames[0], kAxisNames[1], kAxisNames[2]});
    for (int i = 0; i < kAxisCount; ++i) {
      if (auto a = axes->object(kAxisNames[i])) {
        d.axes[i] = read_axis(*a, d.axes[i], d.control.velocity_loop_rate_hz);
      }
      d.axes[i].name = kAxisNames[i];
    }
  }
  if (auto s = r.object("spindle")) {
    s->known({"motor", "inertia_kgm2", "friction", "encoder", "current_sensor",
              "current_controller", "speed_controller", "max_speed_rpm",
              "max_acceleration_rpm_per_s"});
    auto& k = d.spindle;
    if (auto m = s->object("motor")) k.motor = read_motor(*m, k.motor);
    k.inertia_kgm2 = s->non_negative("inertia_kgm2", k.inertia_kgm2);
    if (auto f = s->object("friction")) k.friction = read_lugre(*f, k.friction, true);
    if (auto e = s->object("encoder")) k.encoder = read_encoder(*e, k.encoder);
    if (auto c = s->object("current_sensor"))
      k.current_sensor = read_current_sensor(*c, k.current_sensor);
    if (auto c = s->object("current_controller")) {
      k.current_controller = read_current_controller(*c, k.current_controller);
    }
    if (auto c = s->object("speed_controller")) {
      k.speed_controller =
          read_velocity_controller(*c, k.speed_controller, d.control.velocity_loop_rate_hz);
    }
    k.max_speed_rpm = s->positive("max_speed_rpm", k.max_speed_rpm);
    k.max_acceleration_rpm_per_s =
        s->positive("max_acceleration_rpm_per_s", k.max_acceleration_rpm_per_s);
  }
  if (auto ai = r.object("analog_input")) {
    ai->known({"bits", "anti_alias_hz"});
    d.analog_input.bits =
        static_cast<int>(ai->fields().integer_or("bits", d.analog_input.bits, 8, 24));
    d.analog_input.anti_alias_hz = ai->positive("anti_alias_hz", d.analog_input.anti_alias_hz);
  }
  if (d.analog_input.anti_alias_hz >= 0.5 * d.step_rate_hz) {
    r.fail("analog_input.anti_alias_hz",
           "the anti-alias cut-off must lie below half of step_rate_hz");
  }
  if (auto h = r.object("hammer")) {
    h->known({"tips", "tip", "reference_force_N", "direction", "peak_force_N", "peak_force_spread",
              "pulse_width_spread", "double_hit_probability", "double_hit_delay_min_s",
              "double_hit_delay_max_s", "double_hit_ratio_min", "double_hit_ratio_max",
              "overload_probability", "overload_factor_min", "overload_factor_max",
              "sensor_full_scale_N", "sensor_noise_std_N"});
    auto& k = d.hammer;
    if (h->fields().has("tips")) {
      k.tips.clear();
      for (const auto& t : h->fields().objects("tips")) {
        const Reader tr(t);
        tr.known({"name", "pulse_width_s", "shape"});
        HammerTipDefinition tip;
        tip.name = t.string("name");
        if (tip.name.empty()) tr.fail("name", "a tip needs a name");
        if (k.find_tip(tip.name)) tr.fail("name", "tip \"" + tip.name + "\" is defined twice");
        tip.pulse_width_s =
            tr.range("pulse_width_s", tip.pulse_width_s, 2.0 / d.step_rate_hz, 0.05);
        const std::string shape = t.string_or("shape", "hertz");
        if (shape == "hertz") {
          tip.shape = PulseShape::kHertz;
        } else if (shape == "half_sine") {
          tip.shape = PulseShape::kHalfSine;
        } else {
          tr.fail("shape", "unknown pulse shape \"" + shape + "\"",
                  "use \"hertz\" or \"half_sine\"");
        }
        k.tips.push_back(tip);
      }
      if (k.tips.empty()) h->fail("tips", "the hammer needs at least one tip");
    }
    k.tip = h->fields().string_or("tip", k.tip);
    if (!k.find_tip(k.tip)) h->fail("tip", "no tip named \"" + k.tip + "\" in hammer.tips");
    k.reference_force_N = h->positive("reference_force_N", k.reference_force_N);
    k.direction = h->any("direction", k.direction);
    if (k.direction != 1.0 && k.direction != -1.0) h->fail("direction", "must be +1 or -1");
    k.peak_force_N = h->positive("peak_force_N", k.peak_force_N);
    k.peak_force_spread = h->range("peak_force_spread", k.peak_force_spread, 0.0, 1.0);
    k.pulse_width_spread = h->range("pulse_width_spread", k.pulse_width_spread, 0.0, 0.5);
    k.double_hit_probability =
        h->range("double_hit_probability", k.double_hit_probability, 0.0, 1.0);
    k.double_hit_delay_min_s = h->positive("double_hit_delay_min_s", k.double_hit_delay_min_s, 1.0);
    k.double_hit_delay_max_s =
        h->range("double_hit_delay_max_s", k.double_hit_delay_max_s, k.double_hit_delay_min_s, 1.0);
    k.double_hit_ratio_min = h->range("double_hit_ratio_min", k.double_hit_ratio_min, 0.0, 1.0);
    k.double_hit_ratio_max =
        h->range("double_hit_ratio_max", k.double_hit_ratio_max, k.double_hit_ratio_min, 1.0);
    k.overload_probability = h->range("overload_probability", k.overload_probability, 0.0, 1.0);
    k.overload_factor_min = h->range("overload_factor_min", k.overload_factor_min, 1.0, 100.0);
    k.overload_factor_max =
        h->range("overload_factor_max", k.overload_factor_max, k.overload_factor_min, 100.0);
    k.sensor_full_scale_N = h->positive("sensor_full_scale_N", k.sensor_full_scale_N);
    k.sensor_noise_std_N = h->non_negative("sensor_noise_std_N", k.sensor_noise_std_N);
  }
  if (auto c = r.object("cutting")) {
    d.cutting = read_cutting(*c, d.cutting, d.step_rate_hz);
  } else if (std::max(d.cutting.tool_tip.x.natural_frequency_hz,
                      d.cutting.tool_tip.y.natural_frequency_hz) >= 0.1 * d.step_rate_hz) {
    r.fail("cutting", "the tool-tip mode must lie below a tenth of step_rate_hz");
  }
  // Checks that need the whole axis (stability of the friction coupling at this step).
  for (int i = 0; i < kAxisCount; ++i) {
    const AxisDefinition& a = d.axes[i];
    const std::string path = std::string("axes.") + kAxisNames[i];
    const double radius = sticking_spectral_radius(a, d.step_s());
    if (!(radius < 1.0)) {
      r.fail("step_rate_hz",
             "the step is too long for the friction of axis " + a.name +
                 ": the explicitly coupled bristle stiffness/damping is unstable (spectral "
                 "radius " +
                 Reader::text(radius) + ")",
             "raise step_rate_hz or lower " + path +
                 ".friction.sigma0_Nm_per_rad / "
                 "sigma1_Nms_per_rad");
    }
  }
  return d;
}

CoefficientFactors resolved_coefficient_factors(const MachineDefinition& d) {
  if (d.cutting.coefficient_factors) return *d.cutting.coefficient_factors;
  // 1 ± (3 … 15 %) per coefficient, sign and size from the machine seed (stream 70).
  constexpr double kMinDeviation = 0.03;
  constexpr double kMaxDeviation = 0.15;
  RandomSource random(d.seed, 70);
  auto draw = [&] {
    const double size = random.uniform(kMinDeviation, kMaxDeviation);
    return random.chance(0.5) ? 1.0 + size : 1.0 - size;
  };
  CoefficientFactors f;
  f.Ktc = draw();
  f.Krc = draw();
  f.Kac = draw();
  f.Kte = draw();
  f.Kre = draw();
  f.Kae = draw();
  return f;
}

double resolved_runout_angle_rad(const MachineDefinition& d) {
  if (d.cutting.runout_angle_deg) return *d.cutting.runout_angle_deg * physics::kTwoPi / 360.0;
  RandomSource random(d.seed, 71);
  return random.uniform(0.0, physics::kTwoPi);
}

void MachineDefinition::validate() const {
  for (int i = 0; i < kAxisCount; ++i) {
    const auto& f = axes[i].friction;
    if (f.negative.sigma0_Nm_per_rad != f.positive.sigma0_Nm_per_rad ||
        f.negative.sigma1_Nms_per_rad != f.positive.sigma1_Nms_per_rad) {
      throw InputError(
          "sigma0 and sigma1 are shared by both directions",
          std::string("machine definition: field 'axes.") + kAxisNames[i] + ".friction_negative'",
          "set friction.negative's sigma0/sigma1 equal to friction.positive's");
    }
    if (axes[i].name != kAxisNames[i]) {
      throw InputError("axis " + std::to_string(i) + " must be named " + kAxisNames[i],
                       std::string("machine definition: field 'axes.") + kAxisNames[i] + "'");
    }
  }
  (void)machine_from_json(to_json(*this), "machine definition");
}

}  // namespace drivecal::sim
