#include "machining_fixture.hpp"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <random>
#include <regex>
#include <stdexcept>

#include "drivecal/machining/virtual_command.hpp"

namespace drivecal::machining::testing {

std::filesystem::path source_dir() { return DRIVECAL_SOURCE_DIR; }
std::filesystem::path parts_dir() { return source_dir() / "datasets" / "parts"; }

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path.string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

const cutting::ToolTable& shipped_tools() {
  static const cutting::ToolTable table =
      cutting::read_tool_table(source_dir() / "datasets" / "tools" / "tools.json");
  return table;
}

const cutting::MaterialTable& shipped_materials() {
  static const cutting::MaterialTable table =
      cutting::read_material_table(source_dir() / "datasets" / "materials" / "materials.json");
  return table;
}

std::vector<std::string> part_files() {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(parts_dir())) {
    if (entry.path().extension() == ".nc") files.push_back(entry.path().filename().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

PartSpec part(const std::string& file) {
  PartSpec p;
  p.file = file;
  p.text = read_file(parts_dir() / file);
  p.program = nc::parse_program(p.text, file);
  std::smatch m;
  static const std::regex stock_re(R"(--stock ([-0-9.,]+)\))");
  static const std::regex tool_re(R"(; tool +T([0-9]+):.*\(material ([A-Za-z0-9_.-]+)\))");
  if (!std::regex_search(p.text, m, stock_re)) throw std::runtime_error(file + ": no --stock");
  p.stock_mm = m[1];
  p.stock = parse_stock_mm(p.stock_mm);
  if (!std::regex_search(p.text, m, tool_re)) throw std::runtime_error(file + ": no tool line");
  p.tool_id = std::stoi(m[1]);
  p.material = m[2];
  return p;
}

const SimulationResult& simulated(const std::string& file, double resolution_m) {
  static std::map<std::pair<std::string, double>, std::unique_ptr<SimulationResult>> cache;
  auto& slot = cache[{file, resolution_m}];
  if (!slot) {
    const PartSpec p = part(file);
    MachiningOptions options;
    options.resolution_m = resolution_m;
    slot = std::make_unique<SimulationResult>(
        simulate(p.program, p.text, shipped_tools(), p.tool_id,
                 shipped_materials().find(p.material, file), p.stock, options));
  }
  return *slot;
}

TempDir::TempDir() {
  std::random_device rd;
  path_ = std::filesystem::temp_directory_path() /
          ("drivecal_machining_" + std::to_string(rd()) + std::to_string(rd()));
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

}  // namespace drivecal::machining::testing
