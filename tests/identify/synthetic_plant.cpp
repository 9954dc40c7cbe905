#include "synthetic_plant.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace drivecal::identify::testing {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Velocity/position reference: a list of motion pieces evaluated at the position-loop rate.
struct Reference {
  std::vector<double> angle_rad;
  std::vector<double> velocity_rad_per_s;
  double step_s = 0.0;
  double angle = 0.0;  // running
  double velocity = 0.0;

  void push() {
    angle_rad.push_back(angle);
    velocity_rad_per_s.push_back(velocity);
  }
  void dwell(double duration_s) {
    velocity = 0.0;
    for (double t = 0.0; t < duration_s; t += step_s) push();
  }
  // Constant acceleration from the current velocity to v1.
  void ramp_to(double v1, double acceleration) {
    const double v0 = velocity;
    const double duration = std::abs(v1 - v0) / acceleration;
    const auto steps = static_cast<long>(std::ceil(duration / step_s));
    for (long k = 1; k <= steps; ++k) {
      const double v = v0 + (v1 - v0) * static_cast<double>(k) / static_cast<double>(steps);
      angle += 0.5 * (velocity + v) * step_s;
      velocity = v;
      push();
    }
  }
  void hold(double duration_s) {
    for (double t = 0.0; t < duration_s; t += step_s) {
      angle += velocity * step_s;
      push();
    }
  }
  // Back by `distance` with a triangular velocity profile (no constant-velocity part).
  void triangle_back(double distance, double acceleration) {
    const double peak = std::sqrt(distance * acceleration);
    ramp_to(-peak, acceleration);
    ramp_to(0.0, acceleration);
  }
  // Sinusoidal reversals about the current angle.
  void sine(double amplitude, double frequency, int cycles) {
    const double centre = angle;
    const double w = kTwoPi * frequency;
    for (double t = 0.0; t < cycles / frequency; t += step_s) {
      angle = centre + amplitude * std::sin(w * t);
      velocity = amplitude * w * std::cos(w * t);
      push();
    }
    angle = centre;
    velocity = 0.0;
  }
  // Moving-average jerk filter over `window` samples (same on angle and velocity).
  void smooth(int window) {
    for (auto* v : {&angle_rad, &velocity_rad_per_s}) {
      std::vector<double> out(v->size());
      double acc = 0.0;
      for (std::size_t k = 0; k < v->size(); ++k) {
        acc += (*v)[k];
        if (k >= static_cast<std::size_t>(window))
          acc -= (*v)[k - static_cast<std::size_t>(window)];
        const double count =
            static_cast<double>(std::min<std::size_t>(k + 1, static_cast<std::size_t>(window)));
        out[k] = acc / count;
      }
      v->swap(out);
    }
  }
};

class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : engine_(seed) {}
  double operator()() {
    const double u1 = 1.0 - static_cast<double>(engine_() >> 11) * 0x1.0p-53;
    const double u2 = static_cast<double>(engine_() >> 11) * 0x1.0p-53;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace

SyntheticCapture simulate_synthetic_sweep(const SyntheticPlant& p, const SyntheticSweep& sw) {
  const double position_step = 1.0 / p.position_loop_hz;
  Reference ref;
  ref.step_s = position_step;
  ref.dwell(0.3);
  if (sw.presliding) {
    for (double a : sw.presliding_amplitudes_rad) {
      ref.sine(a, sw.presliding_frequency_hz, sw.presliding_cycles);
      ref.dwell(0.2);
    }
    ref.dwell(0.3);
  }
  const double ratio = std::pow(sw.max_speed_rad_per_s / sw.min_speed_rad_per_s,
                                1.0 / std::max(1, sw.speed_count - 1));
  for (int k = 0; k < sw.speed_count; ++k) {
    const double v = sw.min_speed_rad_per_s * std::pow(ratio, k);
    for (int dir : {1, -1}) {
      if (dir < 0 && !sw.negative_direction) {
        ref.triangle_back(v * (sw.hold_s + v / sw.plateau_acceleration_rad_per_s2),
                          sw.plateau_acceleration_rad_per_s2);
        ref.dwell(sw.dwell_s);
        continue;
      }
      ref.ramp_to(dir * v, sw.plateau_acceleration_rad_per_s2);
      ref.hold(sw.hold_s);
      ref.ramp_to(0.0, sw.plateau_acceleration_rad_per_s2);
      ref.dwell(sw.dwell_s);
    }
  }
  for (int c = 0; c < sw.ramp_cycles; ++c) {
    for (int dir : {1, -1}) {
      if (dir < 0 && !sw.negative_direction) {
        const double v = sw.max_speed_rad_per_s;
        ref.triangle_back(v * (sw.ramp_hold_s + v / sw.ramp_acceleration_rad_per_s2),
                          sw.plateau_acceleration_rad_per_s2);
        ref.dwell(sw.dwell_s);
        continue;
      }
      ref.ramp_to(dir * sw.max_speed_rad_per_s, sw.ramp_acceleration_rad_per_s2);
      ref.hold(sw.ramp_hold_s);
      ref.ramp_to(0.0, sw.ramp_acceleration_rad_per_s2);
      ref.dwell(sw.dwell_s);
    }
  }
  ref.dwell(0.3);
  ref.smooth(static_cast<int>(std::lround(0.004 * p.position_loop_hz)));

  SyntheticCapture out;
  out.datasheet = {p.torque_constant_Nm_per_A, p.lead_mm, 0.9};
  capture::Run& run = out.run;
  run.name = "synthetic_sweep";
  run.kind = capture::RunKind::kSweep;
  run.axis = "X";
  run.sample_rate_hz = sw.sample_rate_hz;
  auto& time = run.datasets["time"];
  auto& current = run.datasets["current"];
  auto& velocity = run.datasets["velocity"];
  auto& position = run.datasets["position"];
  time.unit = "s";
  current.unit = "A";
  velocity.unit = "rad/s";
  position.unit = "mm";
  capture::Dataset* nominal = nullptr;
  if (sw.record_nominal_current) {
    nominal = &run.datasets["nominal_current"];
    nominal->unit = "A";
  }

  const double h = 1.0 / p.step_rate_hz;
  const auto velocity_divider = static_cast<long>(std::lround(p.step_rate_hz / p.velocity_loop_hz));
  const auto position_divider = static_cast<long>(std::lround(p.step_rate_hz / p.position_loop_hz));
  const auto sample_divider = static_cast<long>(std::lround(p.step_rate_hz / sw.sample_rate_hz));
  const double tv = velocity_divider * h;
  const double q = kTwoPi / static_cast<double>(p.encoder_counts_per_rev);
  const double current_alpha = 1.0 - std::exp(-kTwoPi * p.current_bandwidth_hz * h);
  const double report_alpha = 1.0 - std::exp(-kTwoPi * p.reported_velocity_filter_hz * tv);
  const double loop_alpha = 1.0 - std::exp(-kTwoPi * p.velocity_filter_hz * tv);
  const double mm_per_rad = p.lead_mm / kTwoPi;
  Gaussian noise(p.seed);

  double th1 = 0.0, w1 = 0.0, th2 = 0.0, w2 = 0.0, z = 0.0, i = 0.0;
  double i_cmd = 0.0, integrator = 0.0, w_cmd = 0.0, position_correction = 0.0;
  double th_meas_prev = 0.0, w_meas = 0.0, w_report = 0.0, w_loop = 0.0;
  // Equilibrium with the constant load: current, velocity integrator and coupling carry it.
  i = i_cmd = integrator = p.load_torque_Nm / p.torque_constant_Nm_per_A;
  th1 = p.load_torque_Nm / p.coupling_stiffness_Nm_per_rad;
  th_meas_prev = std::floor(th1 / q) * q;
  const std::size_t n_ref = ref.angle_rad.size();
  const long total_steps = static_cast<long>(n_ref) * position_divider;
  for (long step = 0; step < total_steps; ++step) {
    // Friction on the load side: LuGre, z by implicit Euler for v frozen over the step.
    const SyntheticFriction& f = w2 < 0.0 ? p.negative : p.positive;
    const double r = w2 / f.stribeck_velocity_rad_s;
    const double g = f.coulomb_Nm + (f.static_Nm - f.coulomb_Nm) * std::exp(-r * r);
    const double z_next = (z + w2 * h) / (1.0 + p.sigma0_Nm_per_rad * std::abs(w2) * h / g);
    const double friction = p.sigma0_Nm_per_rad * z_next + p.sigma1_Nms_per_rad * (z_next - z) / h +
                            f.viscous_Nms_per_rad * w2;
    z = z_next;
    // Mechanics, semi-implicit Euler.
    const double coupling =
        p.coupling_stiffness_Nm_per_rad * (th1 - th2) + p.coupling_damping_Nms_per_rad * (w1 - w2);
    w1 += h * (p.torque_constant_Nm_per_A * i - coupling) / p.motor_inertia_kgm2;
    w2 += h * (coupling - friction - p.load_torque_Nm) / p.load_inertia_kgm2;
    th1 += h * w1;
    th2 += h * w2;
    i += current_alpha * (i_cmd - i);
    // Control.
    const long tick = step + 1;
    const double th_meas = std::floor(th1 / q) * q;
    if (tick % position_divider == 0) {
      const std::size_t k =
          std::min<std::size_t>(static_cast<std::size_t>(tick / position_divider), n_ref - 1);
      position_correction = p.position_kv_per_s * (ref.angle_rad[k] - th_meas);
    }
    if (tick % velocity_divider == 0) {
      // Fine interpolation of the feed-forward velocity at the velocity-loop rate.
      const double u = static_cast<double>(tick) / static_cast<double>(position_divider);
      const std::size_t k0 = std::min<std::size_t>(static_cast<std::size_t>(u), n_ref - 1);
      const std::size_t k1 = std::min<std::size_t>(k0 + 1, n_ref - 1);
      const double frac = u - std::floor(u);
      w_cmd = (1.0 - frac) * ref.velocity_rad_per_s[k0] + frac * ref.velocity_rad_per_s[k1] +
              position_correction;
      w_meas = (th_meas - th_meas_prev) / tv;
      th_meas_prev = th_meas;
      w_report += report_alpha * (w_meas - w_report);
      w_loop += loop_alpha * (w_meas - w_loop);
      const double e = w_cmd - w_loop;
      const double limit = p.current_limit_A;
      const double unclamped = p.velocity_kp_A_s_per_rad * e + integrator;
      const bool saturating = (unclamped > limit && e > 0.0) || (unclamped < -limit && e < 0.0);
      if (!saturating) integrator += p.velocity_ki_A_per_rad * tv * e;
      i_cmd = std::clamp(p.velocity_kp_A_s_per_rad * e + integrator, -limit, limit);
    }
    if (tick % sample_divider == 0) {
      time.values.push_back(static_cast<double>(tick) * h);
      const double measured =
          std::round((i + p.current_noise_A * noise()) / p.current_lsb_A) * p.current_lsb_A;
      current.values.push_back(
          std::clamp(measured, -p.current_full_scale_A, p.current_full_scale_A));
      velocity.values.push_back(w_report);
      position.values.push_back(std::round(th2 * mm_per_rad / p.scale_resolution_mm) *
                                p.scale_resolution_mm);
      if (nominal != nullptr) nominal->values.push_back(i_cmd);
    }
  }
  run.samples = time.values.size();
  return out;
}

}  // namespace drivecal::identify::testing
