#include "detect/synthetic_cut.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace drivecal::detect::testing {
namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * kPi;
constexpr int kSamplesPerToothForStates = 64;
constexpr double kGainStep = 0.01;  // relative f_t step of the central difference
}  // namespace

Segment air(double length_m, std::int64_t block) {
  Segment s;
  s.length_m = length_m;
  s.block = block;
  return s;
}

Segment cut(double length_m, double a_m, double phi_st, double phi_ex, std::int64_t block) {
  Segment s;
  s.length_m = length_m;
  s.a0_m = s.a1_m = a_m;
  s.phi_st0 = s.phi_st1 = phi_st;
  s.phi_ex0 = s.phi_ex1 = phi_ex;
  s.block = block;
  return s;
}

Segment slot(double length_m, double a_m, std::int64_t block) {
  return cut(length_m, a_m, 0.0, kPi, block);
}

Segment transition(double length_m, const Segment& from, const Segment& to, std::int64_t block) {
  Segment s;
  s.length_m = length_m;
  s.a0_m = from.a1_m;
  s.a1_m = to.a0_m;
  // Angles of an air side are taken from the cutting side (only the depth ramps).
  const bool from_air = from.a1_m <= 0.0, to_air = to.a0_m <= 0.0;
  s.phi_st0 = from_air ? to.phi_st0 : from.phi_st1;
  s.phi_ex0 = from_air ? to.phi_ex0 : from.phi_ex1;
  s.phi_st1 = to_air ? from.phi_st1 : to.phi_st0;
  s.phi_ex1 = to_air ? from.phi_ex1 : to.phi_ex0;
  s.block = block;
  return s;
}

double SyntheticCut::Loads::resultant() const { return std::hypot(fx_N, fy_N); }

SyntheticCut::SyntheticCut(std::vector<Segment> segments, CutOptions options)
    : segments_(std::move(segments)), options_(std::move(options)) {
  double s = 0.0;
  for (const Segment& seg : segments_) {
    starts_.push_back(s);
    s += seg.length_m;
  }
  total_length_m_ = s;
  build_states();
}

double SyntheticCut::nominal_speed_m_per_s() const {
  return options_.flutes * options_.rpm / 60.0 * options_.feed_per_tooth_m;
}

SyntheticCut::Engagement SyntheticCut::engagement_at(double s_m) const {
  Engagement e;
  if (segments_.empty()) return e;
  if (s_m < 0.0 || s_m >= total_length_m_) {
    e.block = s_m < 0.0 ? segments_.front().block : segments_.back().block + 1;
    return e;
  }
  const auto it = std::upper_bound(starts_.begin(), starts_.end(), s_m);
  const std::size_t i = static_cast<std::size_t>(it - starts_.begin()) - 1;
  const Segment& g = segments_[i];
  const double u = g.length_m > 0.0 ? (s_m - starts_[i]) / g.length_m : 0.0;
  e.a_m = g.a0_m + u * (g.a1_m - g.a0_m);
  e.phi_st = g.phi_st0 + u * (g.phi_st1 - g.phi_st0);
  e.phi_ex = g.phi_ex0 + u * (g.phi_ex1 - g.phi_ex0);
  e.block = g.block;
  return e;
}

SyntheticCut::Loads SyntheticCut::loads(const Engagement& e, double tooth0_angle, double ft_m,
                                        double kc, double ke, int broken, bool tip_lost,
                                        bool nominal) const {
  Loads l;
  if (!e.engaged() || tip_lost) return l;
  const int n = options_.flutes;
  const double pitch = kTwoPi / n;
  for (int j = 0; j < n; ++j) {
    if (j == broken) continue;
    double phi = std::fmod(tooth0_angle - j * pitch, kTwoPi);
    if (phi < 0.0) phi += kTwoPi;
    if (phi < e.phi_st || phi > e.phi_ex) continue;
    const int m = (broken >= 0 && (j - 1 + n) % n == broken) ? 2 : 1;
    double dr = 0.0;
    if (!nominal) {
      auto r = [&](int k) {
        return options_.runout_m * std::cos(((k % n) + n) % n * pitch - options_.runout_angle_rad);
      };
      dr = r(j) - r(j - m);
    }
    const double h = m * ft_m * std::sin(phi) + dr;
    if (h <= 0.0) continue;
    const double ft = kc * options_.Ktc * e.a_m * h + ke * options_.Kte * e.a_m;
    const double fr = kc * options_.Krc * e.a_m * h + ke * options_.Kre * e.a_m;
    l.torque_Nm += ft * options_.radius_m;
    l.fx_N += -ft * std::cos(phi) - fr * std::sin(phi);
    l.fy_N += ft * std::sin(phi) - fr * std::cos(phi);
  }
  return l;
}

void SyntheticCut::build_states() {
  state_ds_m_ = nominal_speed_m_per_s() * options_.state_period_s;
  const int count = static_cast<int>(total_length_m_ / state_ds_m_) + 2;
  const int samples = options_.flutes * kSamplesPerToothForStates;
  const double ft = options_.feed_per_tooth_m;
  states_.resize(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    State& st = states_[static_cast<std::size_t>(k)];
    st.s_m = k * state_ds_m_;
    const Engagement e = engagement_at(st.s_m);
    st.block = e.block;
    VirtualReference& r = st.ref;
    r.located = true;
    r.engaged = e.engaged();
    r.feed_per_tooth_m = ft;
    if (!r.engaged) continue;
    auto mean = [&](double f) {
      double t = 0.0, res = 0.0;
      for (int i = 0; i < samples; ++i) {
        const Loads l = loads(e, kTwoPi * (i + 0.5) / samples, f, 1.0, 1.0, -1, false, true);
        t += l.torque_Nm;
        res += l.resultant();
      }
      return std::pair<double, double>{t / samples, res / samples};
    };
    const auto [t0, r0] = mean(ft);
    const auto [tp, rp] = mean(ft * (1.0 + kGainStep));
    const auto [tm, rm] = mean(ft * (1.0 - kGainStep));
    r.mean_torque_Nm = t0;
    r.mean_resultant_N = r0;
    r.torque_gain_Nm_per_m = (tp - tm) / (2.0 * kGainStep * ft);
    r.resultant_gain_N_per_m = (rp - rm) / (2.0 * kGainStep * ft);
  }
}

void SyntheticCut::run(const std::function<void(const DetectorSample&, const SampleTruth&)>& f,
                       double tail_s) {
  const CutOptions& o = options_;
  const double dt = 1.0 / o.sample_rate_hz;
  const double omega = o.rpm * kTwoPi / 60.0;
  const double v_nom = nominal_speed_m_per_s();
  const auto delay_n = static_cast<std::size_t>(std::lround(o.delay_s * o.sample_rate_hz));
  const auto assumed_n =
      static_cast<std::size_t>(std::lround(o.assumed_delay_s * o.sample_rate_hz));
  const std::size_t hist = std::max(delay_n, assumed_n) + 2;
  std::vector<double> hist_t(hist, 0.0), hist_fx(hist, 0.0), hist_fy(hist, 0.0);
  std::vector<double> hist_s(hist, 0.0), hist_o(hist, 1.0), hist_oc(hist, 1.0);
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double a_t = 1.0 - std::exp(-kTwoPi * o.torque_bandwidth_hz * dt);
  const double a_f = 1.0 - std::exp(-kTwoPi * o.force_bandwidth_hz * dt);
  const double a_o = o.override_lag_s > 0.0 ? 1.0 - std::exp(-dt / o.override_lag_s) : 1.0;
  double t1 = 0.0, t2 = 0.0, fx1 = 0.0, fy1 = 0.0;
  double s = 0.0, o_act = o.override ? o.override(0.0) : 1.0;
  double cut_time = 0.0;
  first_missed_pass_s_.reset();
  bool was_in_arc = false, arc_known = false;
  const double end_t = total_length_m_ / v_nom * 4.0 + 10.0;  // bound for slow overrides
  double tail_start = -1.0;
  for (std::size_t k = 0;; ++k) {
    const double t = k * dt;
    if (t > end_t) break;
    if (s >= total_length_m_) {
      if (tail_start < 0.0) tail_start = t;
      if (t - tail_start > tail_s) break;
    }
    const double o_cmd = o.override ? o.override(t) : 1.0;
    o_act += a_o * (o_cmd - o_act);
    const Engagement e = engagement_at(s);
    const double phi0 = omega * t;
    const int broken = o.breakage_t_s && t >= *o.breakage_t_s ? o.broken_tooth : -1;
    const bool tip_lost = o.tip_loss_t_s && t >= *o.tip_loss_t_s;
    if (e.engaged()) cut_time += dt;
    const double kc = o.true_factor_cutting * (1.0 + o.wear_cutting_per_s * cut_time);
    const double ke = o.true_factor_edge * (1.0 + o.wear_edge_per_s * cut_time);
    const Loads l = loads(e, phi0, o.feed_per_tooth_m * o_act, kc, ke, broken, tip_lost, false);
    // The first pass the broken tooth does not make (its first entry into the cut after the
    // event), or the first load missing after a tip loss.
    if (!first_missed_pass_s_ && (broken >= 0 || tip_lost) && e.engaged()) {
      bool in_arc = false;
      for (int j = 0; j < o.flutes; ++j) {
        if (!tip_lost && j != broken) continue;
        double phi = std::fmod(phi0 - j * kTwoPi / o.flutes, kTwoPi);
        if (phi < 0.0) phi += kTwoPi;
        in_arc = in_arc || (phi >= e.phi_st && phi <= e.phi_ex);
      }
      if (!arc_known) {
        was_in_arc = tip_lost ? false : in_arc;
        arc_known = true;
      }
      if (in_arc && !was_in_arc) first_missed_pass_s_ = t;
      was_in_arc = in_arc;
    }
    // The estimate: low-pass, delay, noise.
    t1 += a_t * (l.torque_Nm - t1);
    t2 += a_t * (t1 - t2);
    fx1 += a_f * (l.fx_N - fx1);
    fy1 += a_f * (l.fy_N - fy1);
    const std::size_t slot_now = k % hist;
    hist_t[slot_now] = t2;
    hist_fx[slot_now] = fx1;
    hist_fy[slot_now] = fy1;
    hist_s[slot_now] = s;
    hist_o[slot_now] = o_act;
    hist_oc[slot_now] = o_cmd;
    const std::size_t d_slot = (k + hist - std::min(k, delay_n)) % hist;
    const std::size_t a_slot = (k + hist - std::min(k, assumed_n)) % hist;
    DetectorSample smp;
    smp.t_s = t;
    smp.block_number = e.block;
    smp.position_m = Eigen::Vector3d(s, 0.0, 0.0);
    smp.tool = o.tool;
    smp.flutes = o.flutes;
    const double theta = phi0 + o.angle_offset_rad;
    smp.spindle_angle_rad = o.angle_in_degrees_wrapped ? std::fmod(theta, kTwoPi) : theta;
    smp.spindle_speed_rad_per_s = omega;
    smp.torque_valid = true;
    smp.torque_Nm = hist_t[d_slot] + o.idle_torque_Nm + o.torque_noise_Nm * normal(rng);
    smp.resultant_valid = true;
    smp.resultant_N = std::hypot(hist_fx[d_slot] + o.force_noise_N * normal(rng),
                                 hist_fy[d_slot] + o.force_noise_N * normal(rng));
    const double s_ref = hist_s[a_slot];
    const auto idx = static_cast<std::size_t>(std::max(0.0, std::floor(s_ref / state_ds_m_)));
    smp.reference = states_[std::min(idx, states_.size() - 1)].ref;
    if (o.lookahead_s > 0.0) {
      const auto ahead_n = static_cast<std::size_t>(std::ceil(o.lookahead_s / o.state_period_s));
      VirtualReference& r = smp.reference;
      r.ahead_known = true;
      r.ahead_engaged = true;
      r.ahead_min_torque_Nm = r.mean_torque_Nm;
      r.ahead_min_resultant_N = r.mean_resultant_N;
      for (std::size_t q = idx; q <= idx + ahead_n; ++q) {
        const VirtualReference& x = states_[std::min(q, states_.size() - 1)].ref;
        r.ahead_engaged = r.ahead_engaged && x.engaged;
        r.ahead_min_torque_Nm = std::min(r.ahead_min_torque_Nm, x.mean_torque_Nm);
        r.ahead_min_resultant_N = std::min(r.ahead_min_resultant_N, x.mean_resultant_N);
      }
    }
    if (s_ref >= total_length_m_) smp.reference.engaged = false;
    smp.feed_override = o.report_actual_override ? hist_o[a_slot] : hist_oc[a_slot];
    SampleTruth truth;
    truth.t_s = t;
    truth.true_torque_Nm = l.torque_Nm;
    truth.true_resultant_N = l.resultant();
    truth.engaged = e.engaged();
    truth.s_m = s;
    f(smp, truth);
    s += v_nom * o_act * dt;
  }
}

std::vector<Segment> engagement_steps_program() {
  const double mm = 1e-3;
  const double half_st = kPi / 2.0;                          // down milling, 50 % immersion
  const double tenth_st = kPi - std::acos(1.0 - 2.0 * 0.1);  // down milling, 10 % immersion
  std::vector<Segment> p;
  const Segment a0 = air(3 * mm, 10);
  const Segment s4 = slot(6 * mm, 4 * mm, 30);
  const Segment s6 = slot(5 * mm, 6 * mm, 40);
  const Segment s2 = slot(5 * mm, 2 * mm, 50);
  const Segment half = cut(5 * mm, 4 * mm, half_st, kPi, 60);
  const Segment tenth = cut(5 * mm, 4 * mm, tenth_st, kPi, 70);
  const Segment gap = air(2 * mm, 80);
  const Segment s4o = slot(8 * mm, 4 * mm, 90);
  const Segment a1 = air(3 * mm, 100);
  const Segment s4b = slot(4 * mm, 4 * mm, 110);
  const Segment a2 = air(2 * mm, 130);
  p.push_back(a0);
  p.push_back(transition(3 * mm, a0, s4, 20));  // gradual entry
  p.push_back(s4);
  p.push_back(transition(0.1 * mm, s4, s6, 40));  // axial step up
  p.push_back(s6);
  p.push_back(transition(0.1 * mm, s6, s2, 50));  // axial step down
  p.push_back(s2);
  p.push_back(transition(0.1 * mm, s2, half, 60));  // radial step (and depth back to 4 mm)
  p.push_back(half);
  p.push_back(transition(0.1 * mm, half, tenth, 70));  // radial step down to 10 %
  p.push_back(tenth);
  p.push_back(transition(0.1 * mm, tenth, gap, 80));  // interrupted cut
  p.push_back(gap);
  p.push_back(transition(0.1 * mm, gap, s4o, 90));
  p.push_back(s4o);                                 // override changes in here
  p.push_back(transition(0.1 * mm, s4o, a1, 100));  // exit by retraction
  p.push_back(a1);
  p.push_back(transition(0.2 * mm, a1, s4b, 110));  // abrupt entry at full depth
  p.push_back(s4b);
  p.push_back(transition(3 * mm, s4b, a2, 120));  // gradual exit
  p.push_back(a2);
  return p;
}

std::function<double(double)> engagement_steps_override(const CutOptions& options) {
  const std::vector<Segment> p = engagement_steps_program();
  double start = 0.0;
  std::size_t i = 0;
  for (; i < p.size() && p[i].block != 90; ++i) start += p[i].length_m;
  for (; i < p.size() && p[i].block == 90 && p[i].a0_m == 0.0; ++i) start += p[i].length_m;
  const double v = options.flutes * options.rpm / 60.0 * options.feed_per_tooth_m;
  const double t0 = start / v, T = p[i].length_m / v;
  return [t0, T](double t) {
    if (t < t0 + 0.2 * T) return 1.0;
    if (t < t0 + 0.45 * T) return 0.6;
    if (t < t0 + 0.7 * T) return 1.3;
    return 1.0;
  };
}

int EventLog::count(int type) const {
  return static_cast<int>(std::count_if(entries.begin(), entries.end(),
                                        [type](const Entry& e) { return e.type == type; }));
}

std::optional<double> EventLog::first_time(int type) const {
  for (const Entry& e : entries) {
    if (e.type == type) return e.t_s;
  }
  return std::nullopt;
}

}  // namespace drivecal::detect::testing
