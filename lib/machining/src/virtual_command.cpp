#include "drivecal/machining/virtual_command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <system_error>
#include <vector>

#include "drivecal/core/error.hpp"
#include "drivecal/core/number_text.hpp"
#include "drivecal/cutting/material.hpp"
#include "drivecal/cutting/tool.hpp"
#include "drivecal/machining/machining_report.hpp"
#include "drivecal/machining/virtual_machining.hpp"
#include "drivecal/nc/program.hpp"
#include "drivecal/process/process_writer.hpp"

#ifndef DRIVECAL_MACHINING_SOURCE_DIR
#define DRIVECAL_MACHINING_SOURCE_DIR ""
#endif

namespace drivecal::machining {
namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open the NC program", path, "check the file name");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw IoError("read error", path);
  return text;
}

std::filesystem::path executable_dir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : exe.parent_path();
}

bool same_file(const std::string& a, const std::string& b) {
  std::error_code error;
  return std::filesystem::exists(b, error) && std::filesystem::equivalent(a, b, error);
}

std::string mm(double m) {
  std::ostringstream s;
  s << m * 1e3;
  return s.str();
}

}  // namespace

workpiece::Stock parse_stock_mm(const std::string& text, const std::string& where) {
  std::vector<double> v;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    std::string number = item;  // spaces after a number are allowed ("0, 0, -30")
    while (!number.empty() && (number.back() == ' ' || number.back() == '\t')) number.pop_back();
    const std::optional<double> value = parse_finite_number(number);
    if (!value) {
      throw InputError("found '" + item + "', expected a number in mm", where,
                       "give the stock as X0,Y0,Z0,X1,Y1,Z1, e.g. 0,0,-30,120,60,0");
    }
    v.push_back(*value);
  }
  if (v.size() != 6 || (!text.empty() && text.back() == ',')) {
    throw InputError("expected 6 numbers X0,Y0,Z0,X1,Y1,Z1 (mm), found " + std::to_string(v.size()),
                     where, "e.g. --stock 0,0,-30,120,60,0");
  }
  workpiece::Stock stock;
  for (int a = 0; a < 3; ++a) {
    stock.min_m[a] = std::min(v[a], v[a + 3]) * 1e-3;
    stock.max_m[a] = std::max(v[a], v[a + 3]) * 1e-3;
    if (!(stock.max_m[a] > stock.min_m[a])) {
      throw InputError(std::string("the stock is empty along ") + "XYZ"[a] + " (" +
                           std::to_string(v[a]) + " = " + std::to_string(v[a + 3]) + " mm)",
                       where, "give two opposite corners of the stock box");
    }
  }
  stock.validate(where);
  return stock;
}

std::filesystem::path find_data_file(const std::string& relative) {
  std::vector<std::filesystem::path> tried;
  std::error_code ec;
  auto found = [&](const std::filesystem::path& p) {
    tried.push_back(p);
    return std::filesystem::is_regular_file(p, ec);
  };
  if (const char* env = std::getenv("DRIVECAL_DATA_DIR"); env != nullptr && *env != '\0') {
    if (found(std::filesystem::path(env) / relative)) return tried.back();
  }
  const auto exe = executable_dir();
  if (!exe.empty()) {
    if (found(exe.parent_path() / "share" / "drivecal" / "datasets" / relative)) {
      return tried.back();
    }
    for (auto dir = exe; !dir.empty(); dir = dir.parent_path()) {
      if (found(dir / "datasets" / relative)) return tried.back();
      if (dir == dir.parent_path()) break;
    }
  }
  const std::string source = DRIVECAL_MACHINING_SOURCE_DIR;
  if (!source.empty() && found(std::filesystem::path(source) / "datasets" / relative)) {
    return tried.back();
  }
  std::string places;
  for (const auto& p : tried) places += (places.empty() ? "" : ", ") + p.string();
  throw IoError("the shipped data file datasets/" + relative + " was not found", places,
                "name the file explicitly or set DRIVECAL_DATA_DIR to the datasets folder");
}

int run_virtual_command(const VirtualCommand& command, std::ostream& out, std::ostream& err) {
  try {
    if (command.output_file.empty()) {
      throw InputError("no process file given", "-o", "name the file to write, e.g. -o part.h5");
    }
    if (same_file(command.program_file, command.output_file)) {
      throw InputError("the process file would overwrite the NC program", command.output_file,
                       "choose another -o file");
    }
    if (command.material.empty()) {
      throw InputError("no material given", "--material",
                       "name one of the material table, e.g. --material Al7075-T6");
    }
    const workpiece::Stock stock = parse_stock_mm(command.stock_mm);
    const std::string tools_file = command.tools_file.empty()
                                       ? find_data_file("tools/tools.json").string()
                                       : command.tools_file;
    const std::string materials_file = command.materials_file.empty()
                                           ? find_data_file("materials/materials.json").string()
                                           : command.materials_file;
    const cutting::ToolTable tools = cutting::read_tool_table(tools_file);
    const cutting::MaterialTable materials = cutting::read_material_table(materials_file);
    const cutting::Material& material = materials.find(command.material, "--material");

    const std::string text = read_text(command.program_file);
    const std::string name = std::filesystem::path(command.program_file).filename().string();
    const nc::Program program = nc::parse_program(text, name);
    int tool_id = command.tool_id.value_or(program_tool(program));
    if (tool_id <= 0) {
      throw InputError("the program calls no tool and no --tool was given", name,
                       "give --tool ID (an id of " + tools_file + ")");
    }
    (void)tools.find(tool_id, "--tool (" + tools_file + ")");

    const SimulationResult result =
        simulate(program, text, tools, tool_id, material, stock, command.options);
    const auto& tool = tools.find(tool_id, tools_file);
    if (!command.quiet) {
      out << "drivecal virtual " << command.program_file << "\n";
      out << "tool              T" << tool.id << " " << tool.name << "\n";
      out << "material          " << material.name << "\n";
      out << "stock             X" << mm(stock.min_m.x()) << "..X" << mm(stock.max_m.x()) << " Y"
          << mm(stock.min_m.y()) << "..Y" << mm(stock.max_m.y()) << " Z" << mm(stock.min_m.z())
          << "..Z" << mm(stock.max_m.z()) << " mm, raster " << mm(command.options.resolution_m)
          << " mm\n";
      out << result.summary.brief_report();
    }
    process::write_process(command.output_file, result.data);
    if (!command.quiet) out << "process file written: " << command.output_file << "\n";
    if (!command.report_directory.empty()) {
      try {
        const MachiningReport report =
            write_machining_report(command.report_directory, result, "drivecal virtual " + name);
        if (!command.quiet) {
          out << "report written: " << report.index.string() << " (" << report.files.size()
              << " plots)\n";
        }
      } catch (const Error& e) {
        err << "drivecal virtual: report: " << e.what() << "\n";
        return 1;
      }
    }
    return 0;
  } catch (const Error& e) {
    err << "drivecal virtual: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    err << "drivecal virtual: unexpected error: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace drivecal::machining
