#pragma once
// The plots of `drivecal virtual --report DIR` (docs/virtual-machining.md, "Report"):
//
//   workpiece.png   the z-map after the program (depth below the stock top as colour) with the
//                   tool-centre path of the feed moves: where the program removed material
//   forces.png      forces on the workpiece Fx, Fy, Fz (per-revolution mean), |Fxy| mean and
//                   peak, spindle torque mean and peak, power, over nominal time at 100 %
//                   override, block boundaries marked
//   engagement.png  radial depth a_e, axial depth a_p, feed per tooth and removal rate over
//                   nominal time, block boundaries marked
//   forces_path.png |Fxy| and torque over the program's path length (what the runtime indexes)
//   index.md        the summary table and the plots

#include <filesystem>
#include <string>
#include <vector>

#include "drivecal/machining/virtual_machining.hpp"

namespace drivecal::machining {

struct MachiningReportFile {
  std::filesystem::path path;
  std::string title;
};

struct MachiningReport {
  std::vector<MachiningReportFile> files;
  std::filesystem::path index;  // DIR/index.md
};

// Writes the plots and index.md into `directory` (created if missing). IoError naming the path
// when a file cannot be written; every file is written under a temporary name and renamed.
MachiningReport write_machining_report(const std::filesystem::path& directory,
                                       const SimulationResult& result, const std::string& title);

}  // namespace drivecal::machining
