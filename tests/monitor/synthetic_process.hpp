#pragma once
// A virtual process file built in code for the monitor's tests: known blocks (no motion, rapid,
// linear cuts, an arc, a repeated block number), states on the 5 ms grid at 100 % override with
// constant path speed per block, and known process values per state (engaged, loads, gains).

#include <Eigen/Core>
#include <cstdint>

#include "drivecal/process/process_data.hpp"

namespace drivecal::monitor::testing {

// Blocks of synthetic_process():
//   N10 no motion (T1 M6 S... M3)
//   N20 G0  (0, 0, 5) mm -> (-10, 0, -2) mm                 air
//   N30 G1  (-10, 0, -2) -> (50, 0, -2) mm at 10 mm/s       engaged from X0 (entry X−5..X0)
//   N40 G3  quarter arc centre (50, 10), radius 10 -> (60, 10, -2) at 10 mm/s, engaged
//   N50 G1  (60, 10, -2) -> (60, 40, -2) at 20 mm/s         engaged, twice the load
//   N30 G1  (60, 40, -2) -> (20, 40, -2) at 10 mm/s         repeated number, air
//   N60 M30 no motion
struct SyntheticProcessOptions {
  double state_period_s = 0.005;
  int flutes = 2;
  double spindle_speed_rad_per_s = 2.0 * 3.14159265358979323846 * 1000.0 / 60.0;
  double load_N = 400.0;        // mean resultant where engaged in N30 (N50: twice)
  double torque_Nm = 4.0;       // mean torque there (N50: twice)
  double gain_N_per_m = 2.0e6;  // resultant gain ∂F/∂f_t
};

process::ProcessData synthetic_process(const SyntheticProcessOptions& options = {});

// Where the tool is at nominal time t (100 % override): block index and position (m).
struct NominalPoint {
  std::size_t block_index = 0;
  std::int64_t block_number = 0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
};
NominalPoint nominal_point(const process::ProcessData& data, double t_nominal_s);

}  // namespace drivecal::monitor::testing
