#pragma once
// What a process file says about how it was made (docs/process-format.md, "Header"): the
// program (full text, so that the runtime can run the same program on a control), the tool, the
// work material, the stock and the simulation settings. Plain numbers only: the process module
// does not depend on lib/cutting (the runtime links this module), the writer copies the fields.
// SI throughout (m, rad, s, N/m², N/m).

#include <Eigen/Core>
#include <string>

namespace drivecal::process {

// The end mill the program was simulated with (the fields of cutting::Tool).
struct ToolDescription {
  int id = 0;                     // tool number, >= 1
  std::string name;               // free text (may be empty)
  std::string shape = "flat";     // "flat" or "bull-nose"
  double diameter_m = 0.0;        // D > 0
  double corner_radius_m = 0.0;   // 0 for flat; 0 < r_c < D/2 for bull-nose
  int flutes = 0;                 // N, 1 <= N <= kMaxFlutes
  double helix_angle_rad = 0.0;   // β, 0 <= β < π/2
  double flute_length_m = 0.0;    // > 0
  double runout_m = 0.0;          // >= 0
  double runout_angle_rad = 0.0;  // finite
  std::string json;  // the tool-table entry as given (JSON text, optional; empty: not stored)
  // InputError naming `where`.field for a value out of range.
  void validate(const std::string& where) const;
};

// The work material and its mechanistic cutting coefficients (linear edge-force model,
// Altintas ch. 2: dF_t = K_tc·h·db + K_te·dS, and likewise r, a).
struct MaterialDescription {
  std::string name;           // key of the material table, e.g. "Al7075-T6"; not empty
  double Ktc_N_per_m2 = 0.0;  // tangential cutting, finite
  double Krc_N_per_m2 = 0.0;  // radial cutting, finite
  double Kac_N_per_m2 = 0.0;  // axial cutting, finite
  double Kte_N_per_m = 0.0;   // tangential edge, finite
  double Kre_N_per_m = 0.0;   // radial edge, finite
  double Kae_N_per_m = 0.0;   // axial edge, finite
  std::string source;         // published source of the coefficients (optional)
  void validate(const std::string& where) const;
};

// Axis-aligned stock box, machine frame.
struct StockBox {
  Eigen::Vector3d min_m{0.0, 0.0, 0.0};
  Eigen::Vector3d max_m{0.0, 0.0, 0.0};  // max_m > min_m component-wise
  void validate(const std::string& where) const;
};

struct ProcessHeader {
  // Root attributes format / format_version are fixed (format.hpp) and not held here.
  std::string creator = "drivecal virtual";  // tool that wrote the file; not empty
  std::string creator_version;               // its version (drivecal::kVersion); not empty
  std::string created_utc;                   // ISO 8601 UTC, "2026-12-13T07:30:00Z"; not empty
  std::string program_name;                  // file name of the NC program; not empty
  std::string program_text;                  // the full NC program text as simulated; not empty
  std::string program_sha256;                // SHA-256 of program_text, 64 lowercase hex digits
  ToolDescription tool;
  MaterialDescription material;
  StockBox stock;
  double raster_resolution_m = 0.0;  // z-map cell size, > 0
  double state_period_s = 0.005;     // nominal time between states, > 0
  int spindle_direction = 1;         // +1 M3 (clockwise from above), -1 M4, 0 none
  int samples_per_tooth = 32;        // force samples per tooth period, >= 1
  std::string options_json;          // further settings of the model as JSON text (optional)
  // InputError naming `where`.field (e.g. "p.h5: /tool: diameter_m must be > 0").
  void validate(const std::string& where) const;
};

}  // namespace drivecal::process
