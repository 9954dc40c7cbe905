// Per-step cost of the z-map: a zig-zag pocket in a 160 x 110 x 30 mm stock with a D20 end
// mill, 5 mm deep, 50 % stepover (first pass a full slot, then half immersion), 1000 mm/min
// sampled every 5 ms (0.083 mm per step), default resolution 0.25 mm. One benchmark iteration =
// one step: engagement() at the new position, then sweep() to it.

#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "drivecal/cutting/tool.hpp"
#include "drivecal/workpiece/height_field.hpp"

namespace {

using drivecal::cutting::Engagement;
using drivecal::cutting::Tool;
using drivecal::cutting::ToolShape;
using drivecal::workpiece::EngagementOptions;
using drivecal::workpiece::HeightField;
using drivecal::workpiece::Stock;

constexpr double kStep_m = 1.0 / 60.0 * 5e-3;  // 1000 mm/min for 5 ms

Tool d20(ToolShape shape) {
  Tool t;
  t.id = 1;
  t.shape = shape;
  t.diameter_m = 20e-3;
  t.corner_radius_m = shape == ToolShape::kBullNoseEndMill ? 2e-3 : 0.0;
  t.flutes = 4;
  t.flute_length_m = 30e-3;
  return t;
}

Stock stock() {
  Stock s;
  s.min_m = {0.0, 0.0, 0.0};
  s.max_m = {160e-3, 110e-3, 30e-3};
  return s;
}

// Tip positions of the zig-zag (passes along X at y = 15, 25, ..., 95 mm, z = 25 mm).
std::vector<Eigen::Vector3d> pocket_path() {
  std::vector<Eigen::Vector3d> corners;
  bool forward = true;
  for (double y = 15e-3; y <= 95.0001e-3; y += 10e-3) {
    const double x0 = forward ? 15e-3 : 145e-3;
    const double x1 = forward ? 145e-3 : 15e-3;
    corners.emplace_back(x0, y, 25e-3);
    corners.emplace_back(x1, y, 25e-3);
    forward = !forward;
  }
  std::vector<Eigen::Vector3d> path;
  for (std::size_t i = 0; i + 1 < corners.size(); ++i) {
    const Eigen::Vector3d d = corners[i + 1] - corners[i];
    const int n = std::max(1, static_cast<int>(d.norm() / kStep_m));
    for (int k = 0; k < n; ++k) path.push_back(corners[i] + d * (static_cast<double>(k) / n));
  }
  path.push_back(corners.back());
  return path;
}

void run_pocket(benchmark::State& state, ToolShape shape, bool do_engagement, bool do_sweep) {
  const Tool tool = d20(shape);
  const std::vector<Eigen::Vector3d> path = pocket_path();
  auto field = std::make_unique<HeightField>(stock());
  field->sweep(tool, path[0] + Eigen::Vector3d(0, 0, 10e-3), path[0]);  // plunge, untimed
  Engagement e;
  const EngagementOptions options;
  std::size_t i = 1;
  std::size_t engaged = 0;
  std::size_t steps = 0;
  for (auto _ : state) {
    if (i == path.size()) {
      state.PauseTiming();
      field = std::make_unique<HeightField>(stock());
      field->sweep(tool, path[0] + Eigen::Vector3d(0, 0, 10e-3), path[0]);
      i = 1;
      state.ResumeTiming();
    }
    const Eigen::Vector3d d = path[i] - path[i - 1];
    if (do_engagement) {
      field->engagement(tool, path[i], d.head<2>(), options, e);
      engaged += e.engaged() ? 1 : 0;
    }
    if (do_sweep) field->sweep(tool, path[i - 1], path[i]);
    benchmark::DoNotOptimize(e);
    ++i;
    ++steps;
  }
  state.counters["steps_per_pocket"] = static_cast<double>(path.size());
  state.counters["engaged_fraction"] = steps ? static_cast<double>(engaged) / steps : 0.0;
}

void BM_PocketStepFlat(benchmark::State& s) { run_pocket(s, ToolShape::kFlatEndMill, true, true); }
void BM_PocketSweepOnlyFlat(benchmark::State& s) {
  run_pocket(s, ToolShape::kFlatEndMill, false, true);
}
void BM_PocketStepBullNose(benchmark::State& s) {
  run_pocket(s, ToolShape::kBullNoseEndMill, true, true);
}

}  // namespace

BENCHMARK(BM_PocketStepFlat)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PocketSweepOnlyFlat)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PocketStepBullNose)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
