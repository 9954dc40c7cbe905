// The virtual machining model on the shipped part programs (docs/virtual-machining.md,
// "Performance"): parsing, interpolation, z-map engagement and sweep, forces per revolution,
// at the default raster (0.25 mm), 16 axial slices, 32 samples per tooth, 5 ms states.
//   build/<dir>/benchmarks/machining/bench_machining [--benchmark_filter=Pocket]
// Counters: nominal machining time of the program, states, wall time per state (µs), and the
// ratio of machining time to wall time. Target (issue 4 §4): the pocket (6.6 min) in ≤ 10 s.

#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "drivecal/cutting/material.hpp"
#include "drivecal/cutting/tool.hpp"
#include "drivecal/machining/virtual_command.hpp"
#include "drivecal/machining/virtual_machining.hpp"
#include "drivecal/nc/program.hpp"

namespace {

using namespace drivecal;

const std::filesystem::path kSource = DRIVECAL_SOURCE_DIR;

std::string read(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void simulate_part(benchmark::State& state, const std::string& file, int tool_id,
                   const std::string& material, const std::string& stock_mm) {
  const std::string text = read(kSource / "datasets" / "parts" / file);
  const auto tools = cutting::read_tool_table(kSource / "datasets" / "tools" / "tools.json");
  const auto materials =
      cutting::read_material_table(kSource / "datasets" / "materials" / "materials.json");
  const auto stock = machining::parse_stock_mm(stock_mm);
  machining::MachiningOptions options;  // defaults: 0.25 mm raster
  machining::SimulationSummary summary;
  double wall_s = 0.0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const nc::Program program = nc::parse_program(text, file);
    const auto result = machining::simulate(program, text, tools, tool_id,
                                            materials.find(material, file), stock, options);
    wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    summary = result.summary;
    benchmark::DoNotOptimize(result.data.states.size());
  }
  state.counters["machining_s"] = summary.machining_time_s;
  state.counters["cutting_s"] = summary.cutting_time_s;
  state.counters["states"] = static_cast<double>(summary.states);
  state.counters["us_per_state"] = 1e6 * wall_s / static_cast<double>(summary.states);
  state.counters["speedup"] = summary.machining_time_s / wall_s;
}

void BM_Pocket(benchmark::State& state) {
  simulate_part(state, "pocket.nc", 2, "Al7075-T6", "0,0,-30,120,80,0");
}
BENCHMARK(BM_Pocket)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

void BM_Fig3Slot1000rpm(benchmark::State& state) {
  simulate_part(state, "fig3_slot_1000rpm.nc", 1, "Al7075-T6", "0,0,-30,120,60,0");
}
BENCHMARK(BM_Fig3Slot1000rpm)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
