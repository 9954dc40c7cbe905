// Writes the seed corpus of fuzz_process_reader (fuzz/process_reader/corpus/) with the real
// writer:   process_fuzz_seeds OUT_DIR
// small process files (a few blocks, a few dozen states): compressed, uncompressed, with no
// states, and with a block number that repeats.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "drivecal/core/error.hpp"
#include "drivecal/process/process_writer.hpp"

namespace {

using namespace drivecal::process;

ProcessData small_process(int flutes, std::size_t max_states, bool repeat_number) {
  ProcessData data;
  ProcessHeader& h = data.header;
  h.creator = "process_fuzz_seeds";
  h.creator_version = "1";
  h.created_utc = "2026-12-13T08:00:00Z";
  h.program_name = "SEED.nc";
  h.program_text = "N10 S3000 M3\nN20 G1 X1 F600\nN30 X1.5\nN40 M30\n";
  h.program_sha256 = "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef";
  h.tool.id = 1;
  h.tool.name = "D10";
  h.tool.diameter_m = 0.01;
  h.tool.flutes = flutes;
  h.tool.helix_angle_rad = 0.5;
  h.tool.flute_length_m = 0.02;
  h.material.name = "Al6061";
  h.material.Ktc_N_per_m2 = 700e6;
  h.material.Krc_N_per_m2 = 200e6;
  h.stock.min_m = {0, 0, -0.01};
  h.stock.max_m = {0.05, 0.02, 0};
  h.raster_resolution_m = 5e-4;
  data.states.flutes = flutes;
  const double feed = 0.01;  // m/s
  const std::vector<std::pair<std::int64_t, double>> moves = {
      {10, 0.0}, {20, 0.001}, {repeat_number ? 20 : 30, 0.0005}, {40, 0.0}};
  double t = 0.0;
  double s_total = 0.0;
  for (std::size_t k = 0; k < moves.size(); ++k) {
    ProcessBlock b;
    b.block_index = k;
    b.block_number = moves[k].first;
    b.source_line = static_cast<int>(k) + 1;
    b.motion = moves[k].second > 0.0 ? MotionKind::kLinear : MotionKind::kNone;
    b.start_m = {s_total, 0.0, 0.0};
    b.end_m = {s_total + moves[k].second, 0.0, 0.0};
    b.length_m = moves[k].second;
    b.s_total_start_m = s_total;
    b.feed_m_per_s = feed;
    b.spindle_speed_rad_per_s = 314.0;
    b.t_start_nominal_s = t;
    b.duration_nominal_s = b.length_m / feed;
    data.blocks.push_back(b);
    t += b.duration_nominal_s;
    s_total += b.length_m;
  }
  std::size_t block = 0;
  for (std::size_t i = 0; i < max_states; ++i) {
    const double ti = static_cast<double>(i) * h.state_period_s;
    if (!(ti < t)) break;
    while (!(ti < data.blocks[block].t_start_nominal_s + data.blocks[block].duration_nominal_s)) {
      ++block;
    }
    const ProcessBlock& b = data.blocks[block];
    ProcessState s;
    s.t_nominal_s = ti;
    s.block_index = block;
    s.block_number = b.block_number;
    s.s_in_block_m = std::min(b.length_m, (ti - b.t_start_nominal_s) * feed);
    s.s_total_m = b.s_total_start_m + s.s_in_block_m;
    s.position_m = {s.s_total_m, 0.0, 0.0};
    s.path_direction = {1.0, 0.0, 0.0};
    s.path_velocity_m_per_s = feed;
    s.spindle_speed_rad_per_s = 314.0;
    s.feed_per_tooth_m = feed / (flutes * 50.0);
    s.engaged = i % 3 != 0;
    s.axial_depth_m = s.engaged ? 0.002 : 0.0;
    s.radial_depth_m = s.engaged ? 0.005 : 0.0;
    s.mean_force_N = {-10.0 - i, 20.0 + i, 1.0};
    s.peak_force_N = {-30.0 - i, 40.0 + i, 2.0};
    s.mean_resultant_N = 25.0 + i;
    s.peak_resultant_N = 50.0 + i;
    s.mean_torque_Nm = 0.1 * i;
    s.peak_torque_Nm = 0.2 * i;
    s.mean_power_W = 31.4 * i;
    for (int j = 0; j < flutes; ++j) {
      s.tooth_mean_torque_Nm[j] = 0.1 * i + j;
      s.tooth_mean_resultant_N[j] = 25.0 + i + j;
    }
    s.resultant_gain_N_per_m = 1e6;
    s.torque_gain_Nm_per_m = 5e3;
    s.mrr_m3_per_s = 1e-7;
    data.states.append(s);
  }
  return data;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: process_fuzz_seeds OUT_DIR\n");
    return 2;
  }
  const std::filesystem::path out = argv[1];
  std::filesystem::create_directories(out);
  try {
    WriterOptions options;
    options.chunk_rows = 8;
    options.sync_to_disk = false;
    write_process(out / "compressed.h5", small_process(2, 40, false), options);
    options.deflate_level = 0;
    write_process(out / "plain.h5", small_process(4, 40, true), options);
    write_process(out / "no_states.h5", small_process(1, 0, false), options);
  } catch (const drivecal::Error& e) {
    std::fprintf(stderr, "process_fuzz_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
