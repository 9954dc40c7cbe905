// Mechanistic milling force model (docs/cutting-model.md; equation numbers refer to it).
#include "drivecal/cutting/milling_force.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "drivecal/core/error.hpp"

namespace drivecal::cutting {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr int kMinSamplesPerTooth = 4;
constexpr int kMaxSamplesPerTooth = 4096;
// A feed per tooth below this (1 nm) has no direction: the process gains are reported as 0.
constexpr double kMinFeedForGain_m = 1.0e-9;

static_assert(kMaxFlutes <= 32, "cutting-teeth bit mask is 32 bits wide");

// Into [0, 2π). Non-finite or absurdly large angles (whose remainder is rounding noise) map to 0
// so that index arithmetic on the result stays bounded whatever the input.
double wrap_2pi(double angle_rad) noexcept {
  double a = angle_rad - kTwoPi * std::floor(angle_rad / kTwoPi);
  if (a >= kTwoPi) a -= kTwoPi;  // rounding of floor for tiny negative angles
  return a >= 0.0 && a < kTwoPi ? a : 0.0;
}

// Length of the edge profile (meridian curve) between heights z0 < z1: ∫ dz / sin κ (eq. 6);
// on the torus corner that is r_c·Δκ, on the cylinder Δz.
double profile_length_m(const Tool& tool, double z0, double z1) noexcept {
  const double rc = tool.shape == ToolShape::kBullNoseEndMill ? tool.corner_radius_m : 0.0;
  if (rc <= 0.0) return z1 - z0;
  double length = 0.0;
  if (z0 < rc) {
    const double zc = std::min(z1, rc);
    length += rc * (tool.kappa_at_rad(zc) - tool.kappa_at_rad(z0));
  }
  if (z1 > rc) length += z1 - std::max(z0, rc);
  return length;
}

// Engaged angular interval normalised so that begin ∈ [0, 2π).
struct Interval {
  double begin = 0.0;
  double end = 0.0;
};

// What is fixed for one axial slice of one engagement.
struct SliceGeometry {
  std::array<Interval, SliceEngagement::kMaxIntervals> intervals{};
  std::size_t interval_count = 0;
  double r_m = 0.0;  // nominal local radius r(z) (eq. 1)
  double sin_kappa = 1.0;
  double cos_kappa = 0.0;
  double db_m = 0.0;     // chip width along the edge (eq. 6)
  double lag_rad = 0.0;  // helix lag z·tan β / R (eq. 3)
  // Eqs. 6–8 folded for this slice, with h the chip thickness of eq. 4:
  //   dF_t = Pt·h + Qt,  dF_r·sin κ + dF_a·cos κ = Ph·h + Qh,  dF_z = Pz·h + Qz.
  double Pt = 0.0, Qt = 0.0, Ph = 0.0, Qh = 0.0, Pz = 0.0, Qz = 0.0;

  bool contains(double theta) const noexcept {  // theta ∈ [0, 2π)
    for (std::size_t i = 0; i < interval_count; ++i) {
      const Interval& in = intervals[i];
      if ((theta >= in.begin && theta < in.end) ||
          (theta + kTwoPi >= in.begin && theta + kTwoPi < in.end)) {
        return true;
      }
    }
    return false;
  }
};

struct Geometry {
  std::array<SliceGeometry, Engagement::kMaxSlices> slices{};
  std::size_t count = 0;
};

// Sorts intervals (begin ∈ [0, 2π), end − begin < 2π) by begin and merges overlapping ones,
// also across θ = 0, so that every angle is counted once. True when they cover the circle.
bool merge_intervals(std::array<Interval, SliceEngagement::kMaxIntervals>& in,
                     std::size_t& count) noexcept {
  for (std::size_t i = 1; i < count; ++i) {  // insertion sort, at most 4 elements
    for (std::size_t k = i; k > 0 && in[k].begin < in[k - 1].begin; --k)
      std::swap(in[k], in[k - 1]);
  }
  std::size_t n = 0;
  for (std::size_t i = 0; i < count; ++i) {
    if (n > 0 && in[i].begin <= in[n - 1].end) {
      in[n - 1].end = std::max(in[n - 1].end, in[i].end);
    } else {
      in[n++] = in[i];
    }
  }
  // The last may wrap through θ = 0 into the first ones.
  while (n > 1 && in[n - 1].end >= in[0].begin + kTwoPi) {
    in[n - 1].end = std::max(in[n - 1].end, in[0].end + kTwoPi);
    for (std::size_t i = 1; i < n; ++i) in[i - 1] = in[i];
    --n;
  }
  count = n;
  return n > 0 && in[n - 1].end - in[0].begin >= kTwoPi && n == 1;
}

// Slices that can cut: inside the flute length, with material.
void build_geometry(const Tool& tool, const Engagement& engagement, Geometry& out) noexcept {
  out.count = 0;
  const double R = tool.radius_m();
  const double tan_beta = std::tan(tool.helix_angle_rad);
  const std::size_t n = std::min(engagement.slice_count, Engagement::kMaxSlices);
  for (std::size_t i = 0; i < n; ++i) {
    const SliceEngagement& s = engagement.slices[i];
    const std::size_t intervals = std::min(s.interval_count, SliceEngagement::kMaxIntervals);
    if (intervals == 0 || !(s.dz_m > 0.0)) continue;
    const double z0 = std::max(0.0, s.z_m - 0.5 * s.dz_m);
    const double z1 = std::min(tool.flute_length_m, s.z_m + 0.5 * s.dz_m);
    if (!(z1 > z0)) continue;  // shank or below the tip: no cutting edge
    SliceGeometry& g = out.slices[out.count];
    g.interval_count = 0;
    bool full_circle = false;
    for (std::size_t k = 0; k < intervals; ++k) {
      const AngleInterval& a = s.intervals[k];
      const double width = a.end_rad - a.begin_rad;
      if (!(width > 0.0)) continue;
      full_circle = full_circle || width >= kTwoPi;
      Interval& in = g.intervals[g.interval_count++];
      in.begin = wrap_2pi(a.begin_rad);
      in.end = in.begin + std::min(width, kTwoPi);
    }
    full_circle = full_circle || merge_intervals(g.intervals, g.interval_count);
    if (full_circle) {
      g.interval_count = 1;
      g.intervals[0] = {0.0, kTwoPi};
    }
    if (g.interval_count == 0) continue;
    const double z = 0.5 * (z0 + z1);
    g.r_m = tool.radius_at_m(z);
    if (tool.shape == ToolShape::kBullNoseEndMill && z < tool.corner_radius_m) {
      const double kappa = tool.kappa_at_rad(z);
      g.sin_kappa = std::sin(kappa);
      g.cos_kappa = std::cos(kappa);
    } else {
      g.sin_kappa = 1.0;  // κ = π/2
      g.cos_kappa = 0.0;
    }
    g.db_m = profile_length_m(tool, z0, z1);
    g.lag_rad = R > 0.0 ? z * tan_beta / R : 0.0;
    ++out.count;
  }
}

// The coefficient products of each slice (eqs. 6–8): h_n = h·sin κ, width db, edge length db.
void fold_coefficients(double Ktc, double Krc, double Kac, double Kte, double Kre, double Kae,
                       Geometry& geometry) noexcept {
  for (std::size_t i = 0; i < geometry.count; ++i) {
    SliceGeometry& g = geometry.slices[i];
    const double sk = g.sin_kappa, ck = g.cos_kappa, db = g.db_m;
    g.Pt = Ktc * sk * db;
    g.Qt = Kte * db;
    g.Ph = (Krc * sk + Kac * ck) * sk * db;
    g.Qh = (Kre * sk + Kae * ck) * db;
    g.Pz = (Krc * ck - Kac * sk) * sk * db;
    g.Qz = (Kre * ck - Kae * sk) * db;
  }
}

// m_j (eq. 4): pitches back to the previous tooth that still cuts; 0 for a broken tooth.
std::array<int, kMaxFlutes> pitches_back(int N, const EdgeState& edges) noexcept {
  std::array<int, kMaxFlutes> m{};
  for (int j = 0; j < N; ++j) {
    if (edges.broken[static_cast<std::size_t>(j)]) continue;
    int back = 1;
    while (back < N && edges.broken[static_cast<std::size_t>((j - back + N) % N)]) ++back;
    m[static_cast<std::size_t>(j)] = back;
  }
  return m;
}

// Everything of the model that does not depend on the spindle angle.
struct Setup {
  int N = 0;
  double pitch_rad = 0.0;
  std::array<int, kMaxFlutes> m{};
  double Ktc = 0, Krc = 0, Kac = 0, Kte = 0, Kre = 0, Kae = 0;  // with the edge-state factors
  Eigen::Vector2d feed_m{0.0, 0.0};
  double inverse_feed_per_m = 0.0;  // 1/|f_t| (0 when the feed is below kMinFeedForGain_m)
  bool cuts = false;
};

Setup make_setup(const Tool& tool, const CuttingCoefficients& c, const Eigen::Vector2d& feed_m,
                 const EdgeState& edges) noexcept {
  Setup s;
  s.N = std::clamp(tool.flutes, 1, static_cast<int>(kMaxFlutes));
  s.pitch_rad = kTwoPi / s.N;
  s.m = pitches_back(s.N, edges);
  s.Ktc = edges.cutting_factor * c.Ktc_N_per_m2;
  s.Krc = edges.cutting_factor * c.Krc_N_per_m2;
  s.Kac = edges.cutting_factor * c.Kac_N_per_m2;
  s.Kte = edges.edge_factor * c.Kte_N_per_m;
  s.Kre = edges.edge_factor * c.Kre_N_per_m;
  s.Kae = edges.edge_factor * c.Kae_N_per_m;
  s.feed_m = feed_m;
  const double f = feed_m.norm();
  if (f > kMinFeedForGain_m) s.inverse_feed_per_m = 1.0 / f;
  s.cuts = !edges.tip_lost;
  if (s.cuts) {
    bool any = false;
    for (int j = 0; j < s.N; ++j) any = any || s.m[static_cast<std::size_t>(j)] > 0;
    s.cuts = any;
  }
  return s;
}

// Per slice and tooth: the angle offset from the spindle angle and the runout terms.
struct ToothSlice {
  double alpha_rad = 0.0;  // j·2π/N + lag (eq. 3)
  double r_m = 0.0;        // r_j(z) (eq. 5)
  double dr_m = 0.0;       // r_j − r_{j−m_j} (eq. 5)
};

ToothSlice tooth_slice(const Tool& tool, const Setup& s, const SliceGeometry& g, int j) noexcept {
  ToothSlice t;
  const double psi = j * s.pitch_rad + g.lag_rad;  // tooth j at this height relative to tooth 0
  t.alpha_rad = psi;
  const double rho = tool.runout_m;
  t.r_m = g.r_m;
  if (rho > 0.0) {
    const double lambda = tool.runout_angle_rad;
    const int m = s.m[static_cast<std::size_t>(j)];
    t.r_m += rho * std::cos(psi - lambda);
    t.dr_m = rho * (std::cos(psi - lambda) - std::cos(psi - m * s.pitch_rad - lambda));
  }
  return t;
}

// Accumulators of one instantaneous evaluation, with the derivative along the feed direction.
struct Accumulator {
  double Fx = 0, Fy = 0, Fz = 0, T = 0;
  double dFx = 0, dFy = 0, dT = 0;  // ∂/∂f_t along f̂
  double h_max = 0;
  std::uint32_t teeth = 0;
};

// One tooth on one slice at edge angle θ (eqs. 4–9).
template <class Sums>
inline void cut(const Setup& s, const SliceGeometry& g, double r_m, double dr_m, int j,
                double cos_t, double sin_t, Sums& acc) noexcept {
  const double m = s.m[static_cast<std::size_t>(j)];
  const double fu = s.feed_m.x() * cos_t + s.feed_m.y() * sin_t;  // f_t · u_j
  const double h = m * fu + dr_m;                                 // eq. 4
  if (!(h > 0.0)) return;
  // eqs. 6–7 folded into the slice's products; eq. 8: on the tool, F = dFt·t − dFr·n − dFa·a.
  const double dFt = g.Pt * h + g.Qt;
  const double radial = g.Ph * h + g.Qh;  // dF_r·sin κ + dF_a·cos κ
  acc.Fx += -dFt * sin_t - radial * cos_t;
  acc.Fy += dFt * cos_t - radial * sin_t;
  acc.Fz += g.Pz * h + g.Qz;
  acc.T += dFt * r_m;  // eq. 9
  // ∂/∂f_t along f̂ (eq. 11): ∂h/∂f_t = m·(f̂·u), the set of cutting teeth held fixed.
  const double dh = m * fu * s.inverse_feed_per_m;
  const double ddFt = g.Pt * dh;
  const double dradial = g.Ph * dh;
  acc.dFx += -ddFt * sin_t - dradial * cos_t;
  acc.dFy += ddFt * cos_t - dradial * sin_t;
  acc.dT += ddFt * r_m;
  if constexpr (requires { acc.teeth; }) {
    acc.h_max = std::max(acc.h_max, h * g.sin_kappa);  // h_n, eq. 6
    acc.teeth |= std::uint32_t{1} << j;
  }
}

int popcount(std::uint32_t bits) noexcept {
  int n = 0;
  for (; bits != 0; bits &= bits - 1) ++n;
  return n;
}

}  // namespace

MillingForceModel::MillingForceModel(const Tool& tool, const CuttingCoefficients& coefficients)
    : tool_(tool), coefficients_(coefficients) {
  tool_.validate("MillingForceModel: tool T" + std::to_string(tool.id));
  coefficients_.validate("MillingForceModel: coefficients");
}

const Tool& MillingForceModel::tool() const noexcept { return tool_; }
const CuttingCoefficients& MillingForceModel::coefficients() const noexcept {
  return coefficients_;
}

ForceSample MillingForceModel::at(const Engagement& engagement, double theta_spindle_rad,
                                  const Eigen::Vector2d& feed_per_tooth_m,
                                  double spindle_speed_rad_per_s,
                                  const EdgeState& edges) const noexcept {
  ForceSample out;
  const Setup s = make_setup(tool_, coefficients_, feed_per_tooth_m, edges);
  if (!s.cuts || engagement.slice_count == 0) return out;
  Geometry geometry;
  build_geometry(tool_, engagement, geometry);
  fold_coefficients(s.Ktc, s.Krc, s.Kac, s.Kte, s.Kre, s.Kae, geometry);
  Accumulator acc;
  for (std::size_t i = 0; i < geometry.count; ++i) {
    const SliceGeometry& g = geometry.slices[i];
    for (int j = 0; j < s.N; ++j) {
      if (s.m[static_cast<std::size_t>(j)] == 0) continue;  // broken
      const ToothSlice t = tooth_slice(tool_, s, g, j);
      const double theta = wrap_2pi(theta_spindle_rad + t.alpha_rad);
      if (!g.contains(theta)) continue;
      cut(s, g, t.r_m, t.dr_m, j, std::cos(theta), std::sin(theta), acc);
    }
  }
  out.force_N = Eigen::Vector3d(acc.Fx, acc.Fy, acc.Fz);
  out.torque_Nm = acc.T;
  out.power_W = acc.T * spindle_speed_rad_per_s;
  out.max_chip_thickness_m = acc.h_max;
  out.cutting_teeth = popcount(acc.teeth);
  return out;
}

namespace {

// Per-sample sums of a revolution (no per-tooth bookkeeping). Trivial, so that the buffer is
// not cleared beyond the samples in use: value-initialise (`{}`) for zero.
struct SampleSums {
  double Fx, Fy, Fz, T;
  double dFx, dFy, dT;  // ∂/∂f_t along f̂
};

// Revolutions of up to this many samples are evaluated edge by edge into a buffer of per-sample
// sums (≈ 57 kB on the stack), longer ones sample by sample.
constexpr int kMaxBufferedSamples = 1024;

// Turns the per-sample sums into the revolution aggregates (eq. 10, 11).
class Aggregator {
 public:
  Aggregator(int samples_per_tooth, int samples, double omega) noexcept
      : spt_(samples_per_tooth), samples_(samples), omega_(omega) {}

  void add(int k, const SampleSums& a) noexcept {
    const double F[3] = {a.Fx, a.Fy, a.Fz};
    for (int c = 0; c < 3; ++c) {
      if (std::abs(F[c]) > std::abs(peak_[c])) peak_[c] = F[c];
    }
    const double res = std::hypot(a.Fx, a.Fy);
    sum_Fx_ += a.Fx;
    sum_Fy_ += a.Fy;
    sum_Fz_ += a.Fz;
    sum_T_ += a.T;
    sum_res_ += res;
    out_.peak_resultant_N = std::max(out_.peak_resultant_N, res);
    out_.peak_torque_Nm = std::max(out_.peak_torque_Nm, a.T);
    // eq. 11: ∂|F_xy|/∂f_t = F_xy·∂F_xy/∂f_t / |F_xy|.
    if (res > 0.0) sum_dres_ += (a.Fx * a.dFx + a.Fy * a.dFy) / res;
    sum_dT_ += a.dT;
    tooth_T_ += a.T;
    tooth_res_ += res;
    if ((k + 1) % spt_ == 0) {
      const std::size_t period = static_cast<std::size_t>(k / spt_);
      out_.tooth_mean_torque_Nm[period] = tooth_T_ / spt_;
      out_.tooth_mean_resultant_N[period] = tooth_res_ / spt_;
      tooth_T_ = 0;
      tooth_res_ = 0;
    }
  }

  RevolutionForces finish() noexcept {
    const double inv = 1.0 / samples_;
    out_.mean_force_N = Eigen::Vector3d(sum_Fx_, sum_Fy_, sum_Fz_) * inv;
    out_.peak_force_N = Eigen::Vector3d(peak_[0], peak_[1], peak_[2]);
    out_.mean_resultant_N = sum_res_ * inv;
    out_.mean_torque_Nm = sum_T_ * inv;
    out_.mean_power_W = out_.mean_torque_Nm * omega_;
    out_.resultant_gain_N_per_m = sum_dres_ * inv;
    out_.torque_gain_Nm_per_m = sum_dT_ * inv;
    return out_;
  }

 private:
  int spt_;
  int samples_;
  double omega_;
  RevolutionForces out_;
  double sum_Fx_ = 0, sum_Fy_ = 0, sum_Fz_ = 0, sum_T_ = 0, sum_res_ = 0;
  double sum_dres_ = 0, sum_dT_ = 0;
  double peak_[3] = {0, 0, 0};
  double tooth_T_ = 0, tooth_res_ = 0;
};

// Buffered revolution: each edge (slice, tooth) visits, at the samples of eq. 10, the angles
// A − (k + ½)·Δ with A = θ_0 + j·φ_p + lag; the samples inside an engaged interval form a few
// contiguous index ranges, evaluated with a rotation recurrence for cos/sin. When all teeth are
// alike (no runout, none broken) tooth j's contribution at sample k is tooth 0's at sample
// k − j·S, so only tooth 0 is evaluated and the N shifted copies are summed.
void buffered_revolution(const Tool& tool, const Setup& s, const Geometry& geometry, int spt,
                         double theta0, Aggregator& aggregator) noexcept {
  const int samples = spt * s.N;
  const double step = kTwoPi / samples;
  const double cos_step = std::cos(step), sin_step = std::sin(step);
  bool uniform = tool.runout_m == 0.0;
  for (int j = 0; j < s.N; ++j) uniform = uniform && s.m[static_cast<std::size_t>(j)] == 1;
  std::array<SampleSums, kMaxBufferedSamples> sums;
  std::fill_n(sums.begin(), samples, SampleSums{});
  for (std::size_t i = 0; i < geometry.count; ++i) {
    const SliceGeometry& g = geometry.slices[i];
    for (int j = 0; j < (uniform ? 1 : s.N); ++j) {
      if (s.m[static_cast<std::size_t>(j)] == 0) continue;  // broken
      const ToothSlice t = tooth_slice(tool, s, g, j);
      const double A = wrap_2pi(theta0) + wrap_2pi(t.alpha_rad);  // in [0, 4π)
      for (std::size_t q = 0; q < g.interval_count; ++q) {
        const Interval& in = g.intervals[q];
        // θ_k ∈ [b + 2πn, e + 2πn)  ⇔  (A − e)/Δ − ½ − n·NS < k ≤ (A − b)/Δ − ½ − n·NS.
        const double lo_n = (A - in.end) / step - 0.5;
        const double hi_n = (A - in.begin) / step - 0.5;
        const int n_min = static_cast<int>(std::floor((lo_n - samples) / samples));
        const int n_max = static_cast<int>(std::ceil(hi_n / samples));
        for (int n = n_min; n <= n_max; ++n) {
          const int k_lo = std::max(0, static_cast<int>(std::floor(lo_n - n * samples)) + 1);
          const int k_hi = std::min(samples - 1, static_cast<int>(std::floor(hi_n - n * samples)));
          if (k_lo > k_hi) continue;
          const double x0 = A - (k_lo + 0.5) * step;
          double c = std::cos(x0), sn = std::sin(x0);
          for (int k = k_lo; k <= k_hi; ++k) {
            cut(s, g, t.r_m, t.dr_m, j, c, sn, sums[static_cast<std::size_t>(k)]);
            const double c_next = c * cos_step + sn * sin_step;  // rotate by −Δ
            sn = sn * cos_step - c * sin_step;
            c = c_next;
          }
        }
      }
    }
  }
  for (int k = 0; k < samples; ++k) {
    if (!uniform) {
      aggregator.add(k, sums[static_cast<std::size_t>(k)]);
      continue;
    }
    SampleSums total{};
    for (int j = 0; j < s.N; ++j) {
      const SampleSums& a =
          sums[static_cast<std::size_t>(((k - j * spt) % samples + samples) % samples)];
      total.Fx += a.Fx;
      total.Fy += a.Fy;
      total.Fz += a.Fz;
      total.T += a.T;
      total.dFx += a.dFx;
      total.dFy += a.dFy;
      total.dT += a.dT;
    }
    aggregator.add(k, total);
  }
}

// Sample by sample (long revolutions): per sample one sincos, each edge rotated from it.
void sampled_revolution(const Tool& tool, const Setup& s, const Geometry& geometry, int spt,
                        double theta0, Aggregator& aggregator) noexcept {
  // Per slice and tooth, the angle offset and runout terms, fixed over the revolution. Plain
  // (trivially constructible) so that the 64 × 16 table is not cleared on every call; only the
  // entries written below are read.
  struct Offset {
    double r_m;        // r_j(z)
    double dr_m;       // r_j − r_{j−m_j}
    double cos_alpha;  // of the wrapped offset
    double sin_alpha;
    double alpha_wrapped;  // j·φ_p + lag, in [0, 2π)
  };
  std::array<std::array<Offset, kMaxFlutes>, Engagement::kMaxSlices> offsets;
  for (std::size_t i = 0; i < geometry.count; ++i) {
    for (int j = 0; j < s.N; ++j) {
      Offset& o = offsets[i][static_cast<std::size_t>(j)];
      const ToothSlice t = tooth_slice(tool, s, geometry.slices[i], j);
      o.r_m = t.r_m;
      o.dr_m = t.dr_m;
      o.alpha_wrapped = wrap_2pi(t.alpha_rad);
      o.cos_alpha = std::cos(o.alpha_wrapped);
      o.sin_alpha = std::sin(o.alpha_wrapped);
    }
  }
  const int samples = spt * s.N;
  const double step_rad = kTwoPi / samples;
  for (int k = 0; k < samples; ++k) {
    // Midpoint samples: the spindle turns clockwise, its angle decreases (eq. 10).
    const double theta_s = wrap_2pi(theta0 - (k + 0.5) * step_rad);
    const double cos_s = std::cos(theta_s);
    const double sin_s = std::sin(theta_s);
    SampleSums acc{};
    for (std::size_t i = 0; i < geometry.count; ++i) {
      const SliceGeometry& g = geometry.slices[i];
      for (int j = 0; j < s.N; ++j) {
        if (s.m[static_cast<std::size_t>(j)] == 0) continue;
        const Offset& o = offsets[i][static_cast<std::size_t>(j)];
        double theta = theta_s + o.alpha_wrapped;
        if (theta >= kTwoPi) theta -= kTwoPi;
        if (!g.contains(theta)) continue;
        const double cos_t = cos_s * o.cos_alpha - sin_s * o.sin_alpha;
        const double sin_t = sin_s * o.cos_alpha + cos_s * o.sin_alpha;
        cut(s, g, o.r_m, o.dr_m, j, cos_t, sin_t, acc);
      }
    }
    aggregator.add(k, acc);
  }
}

}  // namespace

RevolutionForces MillingForceModel::revolution(const Engagement& engagement,
                                               const Eigen::Vector2d& feed_per_tooth_m,
                                               double spindle_speed_rad_per_s,
                                               int samples_per_tooth, double theta0_rad,
                                               const EdgeState& edges) const noexcept {
  const Setup s = make_setup(tool_, coefficients_, feed_per_tooth_m, edges);
  if (!s.cuts || engagement.slice_count == 0) return {};
  Geometry geometry;
  build_geometry(tool_, engagement, geometry);
  fold_coefficients(s.Ktc, s.Krc, s.Kac, s.Kte, s.Kre, s.Kae, geometry);
  if (geometry.count == 0) return {};
  const int spt = std::clamp(samples_per_tooth, kMinSamplesPerTooth, kMaxSamplesPerTooth);
  const int samples = spt * s.N;
  Aggregator aggregator(spt, samples, spindle_speed_rad_per_s);
  if (samples <= kMaxBufferedSamples) {
    buffered_revolution(tool_, s, geometry, spt, theta0_rad, aggregator);
  } else {
    sampled_revolution(tool_, s, geometry, spt, theta0_rad, aggregator);
  }
  return aggregator.finish();
}

}  // namespace drivecal::cutting
