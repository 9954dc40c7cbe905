#include "drivecal/sim/cutting_job.hpp"

#include <nlohmann/json.hpp>
#include <set>

#include "drivecal/core/error.hpp"
#include "drivecal/core/json_fields.hpp"

namespace drivecal::sim {
namespace {

using nlohmann::json;

constexpr const char* kFormat = "drivecal-cutting-job";
constexpr int kFormatVersion = 1;
constexpr double kMetresPerMillimetre = 1e-3;
// N/mm² → N/m² and N/mm → N/m.
constexpr double kPascalPerNPerMm2 = 1e6;
constexpr double kNPerMPerNPerMm = 1e3;
constexpr double kHuge = 1e12;

std::string field_where(const JsonFields& f, const std::string& key) {
  return f.source() + ": field '" + f.field(key) + "'";
}

CuttingEventType event_type(const JsonFields& f) {
  const std::string type = f.string("type");
  if (type == "tooth_breakage") return CuttingEventType::kToothBreakage;
  if (type == "tip_loss") return CuttingEventType::kTipLoss;
  if (type == "chatter") return CuttingEventType::kChatter;
  throw InputError("unknown event type \"" + type + "\"", field_where(f, "type"),
                   "use tooth_breakage, tip_loss or chatter");
}

CuttingEvent read_event(const JsonFields& f) {
  f.reject_unknown({"type", "block", "t_s", "tooth", "end_block", "end_t_s", "stiffness_factor",
                    "damping_ratio"});
  CuttingEvent e;
  e.type = event_type(f);
  if (f.has("block")) e.block = static_cast<long>(f.integer("block", 0, 1'000'000'000));
  if (f.has("t_s")) e.t_s = f.number("t_s", 0.0, kHuge);
  if (e.block && e.t_s) {
    throw InputError("give either block or t_s, not both", field_where(f, "t_s"));
  }
  if (f.has("tooth")) {
    if (e.type != CuttingEventType::kToothBreakage) {
      throw InputError("only a tooth_breakage event names a tooth", field_where(f, "tooth"));
    }
    e.tooth = static_cast<int>(f.integer("tooth", 0, 15));
  }
  const bool chatter = e.type == CuttingEventType::kChatter;
  for (const char* key : {"end_block", "end_t_s", "stiffness_factor", "damping_ratio"}) {
    if (f.has(key) && !chatter) {
      throw InputError("only a chatter event has " + std::string(key), field_where(f, key));
    }
  }
  if (f.has("end_block")) e.end_block = static_cast<long>(f.integer("end_block", 0, 1'000'000'000));
  if (f.has("end_t_s")) e.end_t_s = f.number("end_t_s", 0.0, kHuge);
  if (f.has("stiffness_factor")) e.stiffness_factor = f.number("stiffness_factor", 0.001, 1.0);
  if (f.has("damping_ratio")) e.damping_ratio = f.number("damping_ratio", 0.0, 1.0);
  if (e.end_t_s && e.t_s && *e.end_t_s <= *e.t_s) {
    throw InputError("end_t_s must come after t_s", field_where(f, "end_t_s"));
  }
  return e;
}

cutting::CuttingCoefficients read_coefficients(const JsonFields& f) {
  f.reject_unknown({"Ktc_N_per_mm2", "Krc_N_per_mm2", "Kac_N_per_mm2", "Kte_N_per_mm",
                    "Kre_N_per_mm", "Kae_N_per_mm"});
  cutting::CuttingCoefficients c;
  c.Ktc_N_per_m2 = f.number("Ktc_N_per_mm2", 0.0, kHuge) * kPascalPerNPerMm2;
  c.Krc_N_per_m2 = f.number("Krc_N_per_mm2", -kHuge, kHuge) * kPascalPerNPerMm2;
  c.Kac_N_per_m2 = f.number_or("Kac_N_per_mm2", 0.0, -kHuge, kHuge) * kPascalPerNPerMm2;
  c.Kte_N_per_m = f.number_or("Kte_N_per_mm", 0.0, -kHuge, kHuge) * kNPerMPerNPerMm;
  c.Kre_N_per_m = f.number_or("Kre_N_per_mm", 0.0, -kHuge, kHuge) * kNPerMPerNPerMm;
  c.Kae_N_per_m = f.number_or("Kae_N_per_mm", 0.0, -kHuge, kHuge) * kNPerMPerNPerMm;
  c.validate(f.source() + ": field '" + f.path() + "'");
  return c;
}

std::filesystem::path resolve(const std::filesystem::path& base, const std::string& file) {
  const std::filesystem::path p(file);
  return p.is_absolute() || base.empty() ? p : base / p;
}

}  // namespace

std::string_view to_string(CuttingEventType type) noexcept {
  switch (type) {
    case CuttingEventType::kToothBreakage:
      return "tooth_breakage";
    case CuttingEventType::kTipLoss:
      return "tip_loss";
    case CuttingEventType::kChatter:
      return "chatter";
  }
  return "tooth_breakage";
}

void CuttingEvent::validate(const std::string& where) const {
  if (block && t_s) throw InputError("give either block or t_s, not both", where + ".t_s");
  if (t_s && !(*t_s >= 0.0)) throw InputError("must not be negative", where + ".t_s");
  if (tooth < 0 || tooth >= static_cast<int>(16)) {
    throw InputError("must be 0 … 15", where + ".tooth");
  }
  if (stiffness_factor && !(*stiffness_factor > 0.0 && *stiffness_factor <= 1.0)) {
    throw InputError("must lie in (0, 1]", where + ".stiffness_factor");
  }
  if (damping_ratio && !(*damping_ratio >= 0.0 && *damping_ratio <= 1.0)) {
    throw InputError("must lie in [0, 1]", where + ".damping_ratio");
  }
}

void CuttingJob::validate(const std::string& where) const {
  for (int i = 0; i < 3; ++i) {
    if (!(stock.max_m(i) > stock.min_m(i))) {
      throw InputError("the stock box is empty or inverted along " + std::string(1, "XYZ"[i]),
                       where + ".stock_mm", "give [x0, y0, z0, x1, y1, z1] with x1 > x0 ...");
    }
  }
  if (!(resolution_m > 0.0 && resolution_m <= 0.01)) {
    throw InputError("must lie in (0, 10] mm", where + ".resolution_mm");
  }
  material.coefficients.validate(where + ".material");
  if (tools.tools.empty()) throw InputError("the job needs at least one tool", where + ".tools");
  std::set<int> ids;
  for (std::size_t i = 0; i < tools.tools.size(); ++i) {
    const std::string w = where + ".tools[" + std::to_string(i) + "]";
    tools.tools[i].validate(w);
    if (!ids.insert(tools.tools[i].id).second) {
      throw InputError("tool " + std::to_string(tools.tools[i].id) + " is listed twice", w + ".id");
    }
  }
  for (std::size_t i = 0; i < events.size(); ++i) {
    events[i].validate(where + ".events[" + std::to_string(i) + "]");
  }
}

CuttingEvent cutting_event_from_json(const nlohmann::json& object, const std::string& source) {
  return read_event(JsonFields(object, source));
}

CuttingJob cutting_job_from_json(const nlohmann::json& document, const std::string& source,
                                 const std::filesystem::path& base_dir) {
  const JsonFields f(document, source);
  f.reject_unknown({"format", "format_version", "stock_mm", "resolution_mm", "material",
                    "coefficients", "materials", "materials_file", "tools", "tools_file",
                    "events"});
  const std::string format = f.string_or("format", kFormat);
  if (format != kFormat) {
    throw InputError("expected \"" + std::string(kFormat) + "\", found \"" + format + "\"",
                     field_where(f, "format"));
  }
  f.integer_or("format_version", kFormatVersion, kFormatVersion, kFormatVersion);
  CuttingJob job;
  const std::vector<double> stock = f.numbers("stock_mm", -1e6, 1e6);
  if (stock.size() != 6) {
    throw InputError(
        "needs six numbers [x0, y0, z0, x1, y1, z1], found " + std::to_string(stock.size()),
        field_where(f, "stock_mm"));
  }
  job.stock.min_m = Eigen::Vector3d(stock[0], stock[1], stock[2]) * kMetresPerMillimetre;
  job.stock.max_m = Eigen::Vector3d(stock[3], stock[4], stock[5]) * kMetresPerMillimetre;
  for (int i = 0; i < 3; ++i) {
    if (!(job.stock.max_m(i) > job.stock.min_m(i))) {
      throw InputError("the stock box is empty or inverted along " + std::string(1, "XYZ"[i]),
                       field_where(f, "stock_mm"), "give [x0, y0, z0, x1, y1, z1] with x1 > x0");
    }
  }
  job.resolution_m = f.number_or("resolution_mm", 0.25, 0.001, 10.0) * kMetresPerMillimetre;

  // Material: a name, and its nominal coefficients inline or from a material table.
  const int material_sources =
      int(f.has("coefficients")) + int(f.has("materials")) + int(f.has("materials_file"));
  if (material_sources != 1) {
    throw InputError(material_sources == 0 ? "no nominal cutting coefficients"
                                           : "give only one of coefficients, materials, "
                                             "materials_file",
                     field_where(f, "material"),
                     "add \"coefficients\": {...}, a \"materials\" table or a \"materials_file\"");
  }
  job.material.name = f.string("material");
  if (f.has("coefficients")) {
    job.material.coefficients = read_coefficients(f.object("coefficients"));
    job.material.source = "job " + source;
  } else {
    cutting::MaterialTable table;
    std::string table_where;
    if (f.has("materials")) {
      table_where = field_where(f, "materials");
      table = cutting::material_table_from_json(f.json().at("materials"), table_where);
    } else {
      const auto path = resolve(base_dir, f.string("materials_file"));
      table_where = path.string();
      table = cutting::read_material_table(path);
    }
    job.material = table.find(job.material.name, field_where(f, "material"));
  }

  // Tools: a tool-table document inline or a file.
  const int tool_sources = int(f.has("tools")) + int(f.has("tools_file"));
  if (tool_sources != 1) {
    throw InputError(tool_sources == 0 ? "no tools" : "give only one of tools, tools_file",
                     field_where(f, "tools"), "add a \"tools\" table or a \"tools_file\"");
  }
  if (f.has("tools")) {
    job.tools = cutting::tool_table_from_json(f.json().at("tools"), field_where(f, "tools"));
  } else {
    job.tools = cutting::read_tool_table(resolve(base_dir, f.string("tools_file")));
  }
  if (f.has("events")) {
    for (const JsonFields& e : f.objects("events")) job.events.push_back(read_event(e));
  }
  job.validate(source);
  return job;
}

CuttingJob read_cutting_job(const std::filesystem::path& path) {
  return cutting_job_from_json(read_json_file(path.string()), path.string(), path.parent_path());
}

}  // namespace drivecal::sim
