#pragma once
// Shared inputs of the machining tests: the shipped part programs, tools and materials, and
// one simulation per program and resolution, cached (the pocket takes seconds).

#include <filesystem>
#include <string>
#include <vector>

#include "drivecal/cutting/material.hpp"
#include "drivecal/cutting/tool.hpp"
#include "drivecal/machining/virtual_machining.hpp"
#include "drivecal/nc/program.hpp"
#include "drivecal/workpiece/height_field.hpp"

namespace drivecal::machining::testing {

std::filesystem::path source_dir();
std::filesystem::path parts_dir();
std::string read_file(const std::filesystem::path& path);

// The shipped tables (datasets/tools/tools.json, datasets/materials/materials.json).
const cutting::ToolTable& shipped_tools();
const cutting::MaterialTable& shipped_materials();

// What a part program's header comment says: "; stock ... (drivecal virtual --stock ...)",
// "; tool T<n>: ... (material NAME)".
struct PartSpec {
  std::string file;  // file name in datasets/parts
  std::string text;
  nc::Program program;
  std::string stock_mm;  // the --stock argument
  workpiece::Stock stock;
  int tool_id = 0;
  std::string material;
};
std::vector<std::string> part_files();  // *.nc in datasets/parts, sorted
PartSpec part(const std::string& file);

// simulate() of a shipped part with its own stock, tool and material; cached per
// (file, resolution).
const SimulationResult& simulated(const std::string& file, double resolution_m);

// A temporary directory removed at destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace drivecal::machining::testing
