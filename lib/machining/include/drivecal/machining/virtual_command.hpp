#pragma once
// `drivecal virtual PART.nc --material MATERIAL --stock X0,Y0,Z0,X1,Y1,Z1 -o PROCESS.h5
//   [--tool ID] [--tools TOOLS.json] [--materials MATERIALS.json] [--report DIR]
//   [--resolution MM] ...` (docs/virtual-machining.md): parses the program, simulates it with
// the virtual machining model, prints the summary, writes the process file atomically (nothing
// under the output name on any error) and the report when asked.

#include <filesystem>
#include <optional>
#include <ostream>
#include <string>

#include "drivecal/machining/machining_options.hpp"
#include "drivecal/workpiece/height_field.hpp"

namespace drivecal::machining {

struct VirtualCommand {
  std::string program_file;      // the NC part program
  std::optional<int> tool_id;    // --tool; absent: the program's tool call (T word)
  std::string tools_file;        // --tools; empty: the shipped datasets/tools/tools.json
  std::string material;          // --material, a name of the material table
  std::string materials_file;    // --materials; empty: datasets/materials/materials.json
  std::string stock_mm;          // --stock "X0,Y0,Z0,X1,Y1,Z1" in mm (two opposite corners)
  std::string output_file;       // -o, the process file (HDF5)
  std::string report_directory;  // --report; empty: no report
  MachiningOptions options;      // --resolution etc.
  bool quiet = false;            // no summary on `out`
};

// Never throws: every failure becomes one message on `err` ("drivecal virtual: WHERE: WHAT
// (HINT)") and status 1 (2 for an unexpected exception). A report that cannot be written is
// reported and gives status 1; the process file is then still written.
int run_virtual_command(const VirtualCommand& command, std::ostream& out, std::ostream& err);

// "X0,Y0,Z0,X1,Y1,Z1" in mm → Stock (m). The corners may be given in any order per axis.
// InputError naming `where` for a malformed list or an empty box.
workpiece::Stock parse_stock_mm(const std::string& text, const std::string& where = "--stock");

// A file shipped under datasets/ (`relative`, e.g. "materials/materials.json"), looked for in
// order in: $DRIVECAL_DATA_DIR; <executable dir>/../share/drivecal/datasets (an install); the
// datasets/ folder of any parent directory of the executable (a build tree inside the source
// tree); the source tree this library was built from. IoError listing the places when absent.
std::filesystem::path find_data_file(const std::string& relative);

}  // namespace drivecal::machining
