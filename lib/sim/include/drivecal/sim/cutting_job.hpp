#pragma once
// A machining job for virtual-tnc's cutting process (docs/virtual-tnc.md, "Cutting process"):
// the stock clamped on the table, the work material with its NOMINAL cutting coefficients (what
// the virtual model is told; the machine cuts with its own true values, CuttingDefinition), the
// tool table the NC program's T words refer to, and scripted events (tooth breakage, loss of the
// tool tip, chatter) at an NC block or a time. JSON format "drivecal-cutting-job", version 1.

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "drivecal/cutting/material.hpp"
#include "drivecal/cutting/tool.hpp"

namespace drivecal::sim {

enum class CuttingEventType {
  kToothBreakage,  // one tooth breaks off: it stops cutting, the next tooth takes its chip
  kTipLoss,        // the whole cutting part of the tool is gone: nothing cuts any more
  kChatter,        // the tool holder loosens: the tool-tip mode softens (regenerative chatter)
};
std::string_view to_string(CuttingEventType type) noexcept;  // "tooth_breakage", ...

// One scripted event. It fires once, when the NC first executes block `block` or the simulation
// time reaches `t_s` (exactly one of them), or at once when added with neither (operator).
// Breakage and tip loss hit the tool in the spindle when the event fires and last for the rest
// of the job; a chatter event lasts until `end_block` / `end_t_s` (absent: for good).
struct CuttingEvent {
  CuttingEventType type = CuttingEventType::kToothBreakage;
  std::optional<long> block;
  std::optional<double> t_s;
  int tooth = 0;  // breakage: tooth index 0 … flutes − 1
  std::optional<long> end_block;
  std::optional<double> end_t_s;
  // Chatter: the loosened tool-tip mode (absent: the machine definition's chatter_event).
  std::optional<double> stiffness_factor;         // k → factor · k, 0 < factor <= 1
  std::optional<double> damping_ratio;            // ζ → this
  void validate(const std::string& where) const;  // InputError naming where.field
};

struct StockBox {
  Eigen::Vector3d min_m{0.0, 0.0, 0.0};
  Eigen::Vector3d max_m{0.0, 0.0, 0.0};
};

struct CuttingJob {
  StockBox stock;                 // machine (= NC) coordinates
  double resolution_m = 0.25e-3;  // z-map cell size
  cutting::Material material;     // name and NOMINAL coefficients
  cutting::ToolTable tools;       // the tools T words call
  std::vector<CuttingEvent> events;
  void validate(const std::string& where) const;  // InputError naming where.field
};

// Reads a job document (docs/virtual-tnc.md, "Job JSON"). Files the job names (materials_file,
// tools_file) are read relative to `base_dir`. Errors are InputError/IoError whose where names
// "SOURCE: field 'PATH'".
CuttingJob cutting_job_from_json(const nlohmann::json& document, const std::string& source,
                                 const std::filesystem::path& base_dir);
CuttingJob read_cutting_job(const std::filesystem::path& path);
// One event from its JSON object (the "events" entries; also the operator's `event` command).
CuttingEvent cutting_event_from_json(const nlohmann::json& object, const std::string& source);

}  // namespace drivecal::sim
