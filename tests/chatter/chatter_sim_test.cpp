// Which of virtual-tnc's scope signals carry its scripted chatter (docs/chatter.md,
// "Measurements"): the Fig. 3 slot (D20, two flutes, 4 mm deep, 0.2 mm/tooth, 1000 rev/min) on
// the default machine (noise, quantisation, runout, deviating coefficients all on), a chatter
// event for a second, and every scope signal sampled at 10 kHz as the scope does.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <numbers>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "drivecal/chatter/chatter_detector.hpp"
#include "sim/cutting_fixture.hpp"

namespace drivecal::chatter {
namespace {

using namespace drivecal::sim::testing;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kScopeRate_hz = 10000.0;
constexpr double kEventDuration_s = 1.0;

enum Signal { kIX, kIY, kIS, kNX, kNY, kNS, kFuX, kFuY, kDynX, kDynY, kSignals };
const char* const kNames[kSignals] = {"I ist X", "I ist Y", "I ist S", "n ist X", "n ist Y",
                                      "n ist S", "F_unc X", "F_unc Y", "F dyn X", "F dyn Y"};

struct SimRun {
  std::vector<std::array<double, kSignals>> x;
  std::vector<double> t_s, spindle_rad_per_s, deflection_m, x_mm;
  std::vector<unsigned char> chatter, engaged;
  double event_t_s = -1.0;
  double event_end_t_s = -1.0;
  double f_loose_hz = 0.0;
};

// What happens at true X = 22 mm.
enum class Happening { kNothing, kChatter, kToothBreakage, kTipLoss };
struct Scenario {
  Happening happening = Happening::kNothing;
  double stiffness_factor = 1.0;  // chatter: the loosened mode
  double damping_ratio = 0.0;
  double rpm = 1000.0;
  auto key() const { return std::tuple{happening, stiffness_factor, damping_ratio, rpm}; }
};

// Runs the slot; at true X = 22 mm the scenario's event fires (a chatter event lasts event_s).
SimRun simulate_once(const Scenario& scenario, double event_s) {
  const double stiffness_factor = scenario.stiffness_factor;
  const double damping_ratio = scenario.damping_ratio;
  const double rpm = scenario.rpm;
  sim::MachineDefinition d = sim::default_machine();
  sim::Machine m(d);
  m.set_up_job(slot_job());
  load_and_start(m, slot_program(60.0, rpm));
  SimRun r;
  r.f_loose_hz = d.cutting.tool_tip.x.natural_frequency_hz * std::sqrt(stiffness_factor);
  const double ts = 1.0 / kScopeRate_hz;
  double next_sample = ts;
  std::array<double, 3> last_velocity{};
  bool fired = false;
  run_until(
      m, 40.0,
      [&] {
        return m.signals().program_state != sim::ProgramState::kRunning || true_x_mm(m) > 45.0;
      },
      [&] {
        if (!fired && true_x_mm(m) >= 22.0 && scenario.happening != Happening::kNothing) {
          sim::CuttingEvent e;
          if (scenario.happening == Happening::kChatter) {
            e.type = sim::CuttingEventType::kChatter;
            e.stiffness_factor = stiffness_factor;
            e.damping_ratio = damping_ratio;
            e.end_t_s = m.time_s() + event_s;
          } else if (scenario.happening == Happening::kToothBreakage) {
            e.type = sim::CuttingEventType::kToothBreakage;
            e.tooth = 1;
          } else {
            e.type = sim::CuttingEventType::kTipLoss;
          }
          m.add_cutting_event(e);
          r.event_t_s = m.time_s();
          r.event_end_t_s = m.time_s() + event_s;
          fired = true;
        }
        if (m.time_s() + 1e-9 < next_sample) return;
        next_sample += ts;
        const sim::Signals& s = m.signals();
        std::array<double, kSignals> v{};
        for (int a = 0; a < 2; ++a) {
          const sim::AxisDefinition& ax = d.axes[static_cast<std::size_t>(a)];
          const double omega = s.axes[static_cast<std::size_t>(a)].motor_velocity_rad_per_s;
          v[kIX + a] = s.axes[static_cast<std::size_t>(a)].actual_current_A;
          v[kNX + a] = omega * 60.0 / kTwoPi;
          // Uncompensated disturbance force (eq. 1, 2 with the true K_t, J_e; friction is
          // quasi-static and irrelevant at chatter frequencies): K_t i − J_e dΩ/dt.
          const double accel = (omega - last_velocity[static_cast<std::size_t>(a)]) * kScopeRate_hz;
          last_velocity[static_cast<std::size_t>(a)] = omega;
          const double torque =
              ax.motor.torque_constant_Nm_per_A * v[kIX + a] - ax.equivalent_inertia_kgm2() * accel;
          v[kFuX + a] = torque * kTwoPi * ax.screw.efficiency / (ax.screw.lead_mm * 1e-3);
          v[kDynX + a] = s.cutting.dynamometer_N[static_cast<std::size_t>(a)];
        }
        v[kIS] = s.spindle.actual_current_A;
        v[kNS] = s.spindle.speed_rpm;
        r.x.push_back(v);
        r.t_s.push_back(s.t_s);
        r.spindle_rad_per_s.push_back(std::abs(s.spindle.speed_rpm) * kTwoPi / 60.0);
        r.deflection_m.push_back(
            std::hypot(s.cutting.tool_tip_deflection_m[0], s.cutting.tool_tip_deflection_m[1]));
        r.chatter.push_back(s.cutting.chatter ? 1 : 0);
        r.x_mm.push_back(true_x_mm(m));
        r.engaged.push_back(s.cutting.engaged && s.block_number == 60 ? 1 : 0);
      });
  return r;
}

// One simulation per scenario per process (each costs about a second of CPU).
const SimRun& simulate(const Scenario& scenario) {
  static std::map<decltype(scenario.key()), SimRun> cache;
  auto it = cache.find(scenario.key());
  if (it == cache.end()) {
    it = cache.emplace(scenario.key(), simulate_once(scenario, kEventDuration_s)).first;
  }
  return it->second;
}
const SimRun& simulate(double stiffness_factor, double damping_ratio, double rpm = 1000.0) {
  const Happening h = stiffness_factor < 1.0 ? Happening::kChatter : Happening::kNothing;
  return simulate(Scenario{h, stiffness_factor, damping_ratio, rpm});
}

// The scenario's default chatter event (cutting.chatter_event: k × 0.4, ζ 0.025, 759 Hz), two
// lower-frequency loosenings that keep the slot about twice its lobe floor (a_lim ∝ k·ζ), and no
// event (stable).
constexpr double kDefaultFactor = 0.4, kDefaultZeta = 0.025;

ChatterDetectorOptions measurement_options() {
  ChatterDetectorOptions o;  // defaults: N_w 4096, hop 25 ms, band 200 … 2000 Hz, no mode band
  return o;
}

// The detector's window ending at sample `end` of signal k.
ChatterWindow window_at(const SimRun& r, int k, std::size_t end, const ChatterDetectorOptions& o) {
  ChatterDetector det(o);
  ChatterWindow w;
  const std::size_t n = static_cast<std::size_t>(o.window_samples);
  for (std::size_t i = end - n; i < end; ++i) {
    ChatterSample s;
    s.t_s = r.t_s[i];
    s.value[0] = r.x[i][static_cast<std::size_t>(k)];
    s.spindle_speed_rad_per_s = r.spindle_rad_per_s[i];
    s.flutes = 2;
    if (det.push(s)) w = det.last_window();
  }
  return w;
}

std::size_t index_at(const SimRun& r, double t_s) {
  std::size_t i = 0;
  while (i < r.t_s.size() && r.t_s[i] < t_s) ++i;
  return i;
}

// Runs a detector over the whole record of signal k as the monitor would: judged while the cut
// is engaged in the slot block at full immersion.
struct Detection {
  std::vector<ChatterEvent> events;
  double max_indicator = 0.0;
  double max_t_s = 0.0;  // window centre of max_indicator
  double max_hz = 0.0;   // its dominant frequency
};
Detection detect(const SimRun& r, int k, const ChatterDetectorOptions& o) {
  ChatterDetector det(o);
  Detection d;
  for (std::size_t i = 0; i < r.t_s.size(); ++i) {
    ChatterSample s;
    s.t_s = r.t_s[i];
    s.value[0] = r.x[i][static_cast<std::size_t>(k)];
    s.spindle_speed_rad_per_s = r.spindle_rad_per_s[i];
    s.flutes = 2;
    // The monitor's gate from the virtual model: engaged and the engagement steady (the slot's
    // full immersion is reached at X = +10 mm, the tool radius past the stock's edge).
    s.judge = r.engaged[i] != 0 && r.x_mm[i] >= 10.0;
    const bool evaluated = det.push(s);
    if (evaluated && std::getenv("CHATTER_TRACE") && det.last_window().indicator > 0.3) {
      std::printf("    t %.3f ind %.2f f %.1f snr %.0f fr %.3f judged %d level %.3f\n",
                  det.last_window().t_s, det.last_window().indicator,
                  det.last_window().dominant_frequency_hz, det.last_window().snr,
                  det.last_window().forced_ratio, det.last_window().judged,
                  det.last_window().level_change);
    }
    if (evaluated && det.last_window().judged) {
      if (det.last_window().indicator > d.max_indicator) {
        d.max_indicator = det.last_window().indicator;
        d.max_t_s = det.last_window().t_s;
        d.max_hz = det.last_window().dominant_frequency_hz;
      }
    }
    if (det.event_ended()) d.events.push_back(det.event());
  }
  if (det.in_chatter()) d.events.push_back(det.event());
  return d;
}

TEST(ChatterSignals, ReportsWhichScopeSignalsCarryTheScriptedChatter) {
  const double scenarios[][2] = {{kDefaultFactor, kDefaultZeta}, {0.1, 0.1}, {0.04, 0.25}};
  for (const auto& [factor, zeta] : scenarios) {
    const SimRun& r = simulate(factor, zeta);
    ASSERT_GT(r.event_t_s, 0.0);
    const ChatterDetectorOptions o = measurement_options();
    const std::size_t stable_end = index_at(r, r.event_t_s);
    const std::size_t chatter_end = index_at(r, r.event_t_s + 0.95);
    ASSERT_GT(stable_end, 8192u);
    ASSERT_LT(chatter_end, r.t_s.size());
    double defl_stable = 0.0, defl_chatter = 0.0;
    for (std::size_t i = stable_end - 4096; i < stable_end; ++i) {
      defl_stable = std::max(defl_stable, r.deflection_m[i]);
    }
    for (std::size_t i = chatter_end - 4096; i < chatter_end; ++i) {
      defl_chatter = std::max(defl_chatter, r.deflection_m[i]);
    }
    std::printf(
        "stiffness_factor %.2f zeta %.3f: f_loose %.0f Hz, |G_X| %.4f |G_Y| %.4f there; peak "
        "tool-tip deflection stable %.1f um, after 0.95 s of chatter %.1f um\n",
        factor, zeta, r.f_loose_hz,
        std::abs(sim::disturbance_frf(sim::default_machine(), 0, r.f_loose_hz)),
        std::abs(sim::disturbance_frf(sim::default_machine(), 1, r.f_loose_hz)), defl_stable * 1e6,
        defl_chatter * 1e6);
    for (int k = 0; k < kSignals; ++k) {
      const ChatterWindow s = window_at(r, k, stable_end, o);
      const ChatterWindow c = window_at(r, k, chatter_end, o);
      std::printf(
          "  %-8s stable: f %6.1f amp %9.3g snr %7.1f ind %6.2f | chatter: f %6.1f amp %9.3g snr "
          "%9.1f fr %7.3g ind %7.2f\n",
          kNames[k], s.dominant_frequency_hz, std::sqrt(2.0 * s.chatter_power), s.snr, s.indicator,
          c.dominant_frequency_hz, std::sqrt(2.0 * c.chatter_power), c.snr, c.forced_ratio,
          c.indicator);
      if (k == kNS || k == kIS) {
        // The spindle's speed and current carry the chatter at every loosening.
        EXPECT_LT(s.indicator, 0.5) << kNames[k];
        EXPECT_GT(c.indicator, 5.0) << kNames[k];
        EXPECT_NEAR(c.dominant_frequency_hz, r.f_loose_hz, 0.15 * r.f_loose_hz) << kNames[k];
      }
      if ((k == kIX || k == kIY || k == kNX || k == kNY) && factor == kDefaultFactor) {
        // The feed drives do not carry the default event's 759 Hz (|G| < 1 %): nothing within
        // ±15 % of it (their strongest lines elsewhere are quantisation and loop tones).
        ChatterDetectorOptions near = o;
        near.mode_bands = {{0.85 * r.f_loose_hz, 1.15 * r.f_loose_hz}};
        const ChatterWindow c_near = window_at(r, k, chatter_end, near);
        std::printf("  %-8s near %.0f Hz during chatter: f %6.1f amp %9.3g snr %7.1f ind %6.2f\n",
                    kNames[k], r.f_loose_hz, c_near.dominant_frequency_hz,
                    std::sqrt(2.0 * c_near.chatter_power), c_near.snr, c_near.indicator);
        EXPECT_LT(c_near.indicator, 0.5) << kNames[k];
      }
    }
  }
}

TEST(ChatterSignals, DetectsTheDefaultChatterEventOnTheSpindleSpeedAndCurrent) {
  const ChatterDetectorOptions o = measurement_options();
  const SimRun& stable = simulate(1.0, kDefaultZeta);
  const SimRun& chatter = simulate(kDefaultFactor, kDefaultZeta);
  for (const int k : {kNS, kIS}) {
    const Detection none = detect(stable, k, o);
    EXPECT_TRUE(none.events.empty())
        << kNames[k] << " false event at " << none.events.front().start_t_s << " s, f "
        << none.events.front().dominant_frequency_hz;
    const Detection d = detect(chatter, k, o);
    std::printf(
        "%s: stable max indicator %.2f (%.2f s, %.1f Hz); chatter event at %.3f s (%zu events)",
        kNames[k], none.max_indicator, none.max_t_s, none.max_hz, chatter.event_t_s,
        d.events.size());
    for (const ChatterEvent& e : d.events) {
      std::printf(" [start %.3f detected %.3f end %.3f f %.1f peak %.1f]", e.start_t_s,
                  e.detected_t_s, e.end_t_s, e.dominant_frequency_hz, e.peak_indicator);
    }
    std::printf(" chatter ends %.3f s\n", chatter.event_end_t_s);
    ASSERT_EQ(d.events.size(), 1u) << kNames[k];
    const ChatterEvent& e = d.events.front();
    EXPECT_GT(e.detected_t_s, chatter.event_t_s) << kNames[k];
    EXPECT_LT(e.detected_t_s, chatter.event_t_s + 0.8) << kNames[k];
    EXPECT_NEAR(e.dominant_frequency_hz, chatter.f_loose_hz, 0.1 * chatter.f_loose_hz);
    EXPECT_FALSE(e.ongoing) << kNames[k];
    EXPECT_GT(e.end_t_s, chatter.event_end_t_s - 0.3) << kNames[k];
    EXPECT_LT(e.end_t_s, chatter.event_end_t_s + 0.5) << kNames[k];
  }
}

TEST(ChatterSignals, DetectsTheDefaultChatterEventAtTwoThousandRevPerMin) {
  const ChatterDetectorOptions o = measurement_options();
  const SimRun& stable = simulate(1.0, kDefaultZeta, 2000.0);
  const SimRun& chatter = simulate(kDefaultFactor, kDefaultZeta, 2000.0);
  const Detection none = detect(stable, kNS, o);
  EXPECT_TRUE(none.events.empty());
  const Detection d = detect(chatter, kNS, o);
  std::printf("n ist S at 2000 rev/min: stable max indicator %.2f (%.2f s, %.1f Hz); %zu events",
              none.max_indicator, none.max_t_s, none.max_hz, d.events.size());
  for (const ChatterEvent& e : d.events) {
    std::printf(" [start %.3f detected %.3f end %.3f f %.1f peak %.1f]", e.start_t_s,
                e.detected_t_s, e.end_t_s, e.dominant_frequency_hz, e.peak_indicator);
  }
  std::printf(" (event %.3f … %.3f s)\n", chatter.event_t_s, chatter.event_end_t_s);
  ASSERT_EQ(d.events.size(), 1u);
  EXPECT_GT(d.events.front().detected_t_s, chatter.event_t_s);
  EXPECT_LT(d.events.front().detected_t_s, chatter.event_t_s + 0.8);
  EXPECT_NEAR(d.events.front().dominant_frequency_hz, chatter.f_loose_hz,
              0.15 * chatter.f_loose_hz);
}

TEST(ChatterSignals, ABrokenToothOrALostTipStartsNoChatterEvent) {
  // After a breakage every second tooth period carries twice the chip: the odd spindle
  // harmonics become strong forced lines; a lost tip removes the forced vibration at once. The
  // step leaks beside the harmonics while it is inside the window (the level gate), and must not
  // look like chatter. The monitor cannot gate these from the virtual model.
  const ChatterDetectorOptions o = measurement_options();
  for (const Happening h : {Happening::kToothBreakage, Happening::kTipLoss}) {
    const SimRun& broken = simulate(Scenario{h, 1.0, 0.0, 1000.0});
    for (const int k : {kNS, kIS}) {
      const Detection d = detect(broken, k, o);
      std::printf("%s with a %s: max indicator %.2f (%.2f s, %.1f Hz), %zu events\n", kNames[k],
                  h == Happening::kTipLoss ? "lost tip" : "broken tooth", d.max_indicator,
                  d.max_t_s, d.max_hz, d.events.size());
      EXPECT_TRUE(d.events.empty()) << kNames[k];
    }
  }
}

TEST(ChatterSignals, TheFeedDrivesShowOnlyALowFrequencyChatter) {
  const ChatterDetectorOptions o = measurement_options();
  // 759 Hz: nothing on I ist X / Y.
  const SimRun& high = simulate(kDefaultFactor, kDefaultZeta);
  for (const int k : {kIX, kIY}) {
    const Detection d = detect(high, k, o);
    EXPECT_TRUE(d.events.empty()) << kNames[k];
    std::printf("%s at %.0f Hz: max indicator %.2f\n", kNames[k], high.f_loose_hz, d.max_indicator);
  }
  // 379 Hz (k × 0.1, ζ 0.1): I ist X finds it.
  const SimRun& low = simulate(0.1, 0.1);
  const Detection d = detect(low, kIX, o);
  std::printf("I ist X at %.0f Hz: max indicator %.2f, %zu events\n", low.f_loose_hz,
              d.max_indicator, d.events.size());
  ASSERT_FALSE(d.events.empty());
  EXPECT_NEAR(d.events.front().dominant_frequency_hz, low.f_loose_hz, 0.15 * low.f_loose_hz);
  EXPECT_GT(d.events.front().detected_t_s, low.event_t_s);
}

}  // namespace
}  // namespace drivecal::chatter
