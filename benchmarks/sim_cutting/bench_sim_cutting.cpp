// Machine::step at the default 20 kHz while the machine slots Al7075-T6 with a D20 two-flute end
// mill under the seed paper's Fig. 3 conditions (4 × 20 mm, 0.2 mm/tooth, 1000 and 2000
// rev/min), tool-tip dynamics on, against the same machine without a job. Reports the cost per
// step ("us_per_step"), simulated seconds per wall-clock second ("sim_s_per_wall_s"; real time
// needs > 1 on one core) and the engagement queries per simulated second.

#include <benchmark/benchmark.h>

#include <numbers>
#include <string>

#include "drivecal/nc/program.hpp"
#include "drivecal/sim/machine.hpp"

namespace {

using drivecal::sim::Machine;
using drivecal::sim::ProgramState;

constexpr int kStepsPerIteration = 2000;  // 0.1 s simulated

drivecal::sim::CuttingJob fig3_job() {
  drivecal::sim::CuttingJob job;
  job.stock.min_m = {0.0, -0.030, -0.020};
  job.stock.max_m = {0.300, 0.030, 0.0};
  job.material.name = "Al7075-T6";
  auto& c = job.material.coefficients;
  c.Ktc_N_per_m2 = 796e6;
  c.Krc_N_per_m2 = 168e6;
  c.Kac_N_per_m2 = 222e6;
  c.Kte_N_per_m = 27.7e3;
  c.Kre_N_per_m = 30.8e3;
  c.Kae_N_per_m = 1.8e3;
  drivecal::cutting::Tool t;
  t.id = 1;
  t.diameter_m = 0.020;
  t.flutes = 2;
  t.helix_angle_rad = 30.0 * std::numbers::pi / 180.0;
  t.flute_length_m = 0.030;
  job.tools.tools = {t};
  return job;
}

std::string slot(double rpm) {
  const double feed = 0.2 * 2 * rpm;
  return "%B G71 *\nN10 G90 *\nN20 T1 M6 *\nN30 S" + std::to_string(rpm) +
         " M3 *\nN40 G00 X-15 Y0 Z5 *\nN50 G01 Z-4 F2000 *\nN60 G01 X290 F" + std::to_string(feed) +
         " *\nN70 G00 Z5 *\nN80 M30 *\nN99999 %B G71 *\n";
}

// Starts a fresh slot and steps until the tool is fully in the cut.
void start_slot(Machine& m, double rpm, bool job) {
  if (job) m.set_up_job(fig3_job());
  m.reset();
  m.load_program(drivecal::nc::parse_program(slot(rpm), "B.I", m.setpoint_mm()));
  m.cycle_start();
  while (m.signals().block_number != 60 || m.drive(0).truth().table_position_mm < 12.0) m.step();
}

void run(benchmark::State& state, bool job) {
  const double rpm = static_cast<double>(state.range(0));
  Machine m(drivecal::sim::default_machine());
  start_slot(m, rpm, job);
  std::int64_t updates = 0, steps = 0;
  for (auto _ : state) {
    if (m.signals().block_number != 60 || m.drive(0).truth().table_position_mm > 280.0) {
      state.PauseTiming();
      while (m.signals().program_state == ProgramState::kRunning) m.step();
      start_slot(m, rpm, job);
      state.ResumeTiming();
    }
    const std::int64_t before = job ? m.cutting()->engagement_updates() : 0;
    for (int k = 0; k < kStepsPerIteration; ++k) m.step();
    benchmark::DoNotOptimize(m.signals());
    if (job) updates += m.cutting()->engagement_updates() - before;
    steps += kStepsPerIteration;
  }
  state.counters["us_per_step"] =
      benchmark::Counter(kStepsPerIteration * 1e-6, benchmark::Counter::kIsIterationInvariantRate |
                                                        benchmark::Counter::kInvert);
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(
      kStepsPerIteration * m.step_s(), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["engagement_updates_per_sim_s"] =
      static_cast<double>(updates) / (static_cast<double>(steps) * m.step_s());
  if (job && !m.signals().cutting.engaged) state.SkipWithError("not cutting");
}

void BM_StepSlottingFig3(benchmark::State& state) { run(state, true); }
void BM_StepSameProgramWithoutJob(benchmark::State& state) { run(state, false); }
BENCHMARK(BM_StepSlottingFig3)->Arg(1000)->Arg(2000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StepSameProgramWithoutJob)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
