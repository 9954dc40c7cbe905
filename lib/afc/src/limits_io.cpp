#include "drivecal/afc/limits_io.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "drivecal/core/error.hpp"
#include "drivecal/core/json_fields.hpp"

namespace drivecal::afc {
namespace {

constexpr double kPercent = 100.0;

const std::vector<std::string>& row_fields() {
  static const std::vector<std::string> fields = {"tool",
                                                  "name",
                                                  "comment",
                                                  "quantity",
                                                  "reference_N",
                                                  "reference_Nm",
                                                  "reference_virtual_percent",
                                                  "min_override_percent",
                                                  "max_override_percent",
                                                  "air_override_percent",
                                                  "entry_override_percent",
                                                  "entry_time_s",
                                                  "overload_reaction",
                                                  "overload_delay_s",
                                                  "stop_floor_percent",
                                                  "breakage_reaction",
                                                  "wear_limit_ratio"};
  return fields;
}

Reaction read_reaction(const JsonFields& f, const std::string& key, Reaction fallback) {
  if (!f.has(key)) return fallback;
  const std::string text = f.string(key);
  const auto reaction = reaction_from_string(text);
  if (!reaction) {
    throw InputError("unknown reaction '" + text + "'",
                     f.source() + ": field '" + f.field(key) + "'",
                     "expected none, message, feed_hold or nc_stop");
  }
  return *reaction;
}

// One row: fields absent in the row keep the value of `base` (the file's defaults).
ToolLimits read_row(const JsonFields& f, const ToolLimits& base, bool is_tool) {
  std::vector<std::string> known = row_fields();
  if (!is_tool) known.erase(known.begin());  // "tool" only in tool rows
  f.reject_unknown(known);
  ToolLimits row = base;
  row.tool = is_tool ? static_cast<int>(f.integer("tool", 0, 32767)) : 0;
  if (f.has("name")) (void)f.string("name");
  if (f.has("comment")) (void)f.string("comment");
  if (f.has("quantity")) {
    const std::string text = f.string("quantity");
    const auto quantity = quantity_from_string(text);
    if (!quantity) {
      throw InputError("unknown quantity '" + text + "'",
                       f.source() + ": field '" + f.field("quantity") + "'",
                       "expected peak_resultant_force or spindle_torque");
    }
    row.quantity = *quantity;
  }
  const bool torque = row.quantity == ControlledQuantity::kSpindleTorque;
  const char* own_key = torque ? "reference_Nm" : "reference_N";
  const char* other_key = torque ? "reference_N" : "reference_Nm";
  if (f.has(other_key)) {
    throw InputError(std::string("a ") + (torque ? "torque" : "force") + " reference is in " +
                         (torque ? "reference_Nm" : "reference_N"),
                     f.source() + ": field '" + f.field(other_key) + "'",
                     std::string("the quantity is ") + std::string(to_string(row.quantity)));
  }
  const int given = (f.has(own_key) ? 1 : 0) + (f.has("reference_virtual_percent") ? 1 : 0);
  if (given > 1) {
    throw InputError("give one reference, not both",
                     f.source() + ": field '" + f.field("reference_virtual_percent") + "'",
                     std::string("either ") + own_key + " or reference_virtual_percent");
  }
  if (f.has(own_key)) {
    row.reference_kind = ReferenceKind::kAbsolute;
    row.reference = f.number(own_key, 1e-9, 1e9);
  } else if (f.has("reference_virtual_percent")) {
    row.reference_kind = ReferenceKind::kVirtualFraction;
    row.reference = f.number("reference_virtual_percent", 1e-6, 200.0) / kPercent;
  } else if (row.reference_kind == ReferenceKind::kAbsolute && row.quantity != base.quantity) {
    throw InputError("missing reference: the defaults' absolute reference is of another quantity",
                     f.source() + ": field '" + f.field(own_key) + "'",
                     std::string("give ") + own_key + " or reference_virtual_percent");
  }
  row.min_override =
      f.number_or("min_override_percent", row.min_override * kPercent, 0.0, 150.0) / kPercent;
  row.max_override =
      f.number_or("max_override_percent", row.max_override * kPercent, 0.0, 150.0) / kPercent;
  row.air_override =
      f.number_or("air_override_percent", row.air_override * kPercent, 0.0, 150.0) / kPercent;
  row.entry_override =
      f.number_or("entry_override_percent", row.entry_override * kPercent, 0.0, 150.0) / kPercent;
  row.entry_time_s = f.number_or("entry_time_s", row.entry_time_s, 0.0, 60.0);
  row.overload_reaction = read_reaction(f, "overload_reaction", row.overload_reaction);
  row.overload_delay_s = f.number_or("overload_delay_s", row.overload_delay_s, 0.0, 60.0);
  row.stop_floor_override =
      f.number_or("stop_floor_percent", row.stop_floor_override * kPercent, 0.0, 150.0) / kPercent;
  row.breakage_reaction = read_reaction(f, "breakage_reaction", row.breakage_reaction);
  row.wear_limit_ratio = f.number_or("wear_limit_ratio", row.wear_limit_ratio, 1.0, 10.0);
  try {
    row.validate(f.source());
  } catch (const InputError& e) {
    // Name the row's path in front of the field.
    std::string field = e.where();
    const std::string marker = "field '";
    const auto pos = field.find(marker);
    if (pos != std::string::npos && !f.path().empty()) {
      field.insert(pos + marker.size(), f.path() + ".");
    }
    throw InputError(e.what_part(), field, e.hint());
  }
  return row;
}

nlohmann::json row_to_json(const ToolLimits& row, bool is_tool) {
  nlohmann::json j = nlohmann::json::object();
  if (is_tool) j["tool"] = row.tool;
  j["quantity"] = std::string(to_string(row.quantity));
  if (row.reference_kind == ReferenceKind::kAbsolute) {
    j[row.quantity == ControlledQuantity::kSpindleTorque ? "reference_Nm" : "reference_N"] =
        row.reference;
  } else {
    j["reference_virtual_percent"] = row.reference * kPercent;
  }
  j["min_override_percent"] = row.min_override * kPercent;
  j["max_override_percent"] = row.max_override * kPercent;
  j["air_override_percent"] = row.air_override * kPercent;
  j["entry_override_percent"] = row.entry_override * kPercent;
  j["entry_time_s"] = row.entry_time_s;
  j["overload_reaction"] = std::string(to_string(row.overload_reaction));
  j["overload_delay_s"] = row.overload_delay_s;
  j["stop_floor_percent"] = row.stop_floor_override * kPercent;
  j["breakage_reaction"] = std::string(to_string(row.breakage_reaction));
  j["wear_limit_ratio"] = row.wear_limit_ratio;
  return j;
}

}  // namespace

LimitsTable parse_limits(const std::string& text, const std::string& source) {
  const nlohmann::json document = parse_json(text, source);
  const JsonFields root(document, source);
  root.reject_unknown({"format", "version", "comment", "defaults", "tools"});
  const std::string format = root.string("format");
  if (format != kLimitsFormat) {
    throw InputError("not a limits file (format '" + format + "')", source + ": field 'format'",
                     std::string("expected \"") + kLimitsFormat + "\"");
  }
  const long long version = root.integer("version", 0, 1000000);
  if (version != kLimitsFormatVersion) {
    throw InputError("unsupported version " + std::to_string(version), source + ": field 'version'",
                     "this drivecal reads version 1");
  }
  if (root.has("comment")) (void)root.string("comment");
  LimitsTable table;
  if (const auto defaults = root.object_if("defaults")) {
    table.defaults = read_row(*defaults, ToolLimits{}, false);
  }
  for (const JsonFields& row : root.objects("tools")) {
    table.tools.push_back(read_row(row, table.defaults, true));
  }
  for (std::size_t i = 0; i < table.tools.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (table.tools[j].tool == table.tools[i].tool) {
        throw InputError("T" + std::to_string(table.tools[i].tool) +
                             " is listed twice (also tools[" + std::to_string(j) + "])",
                         source + ": field 'tools[" + std::to_string(i) + "].tool'",
                         "one row per tool");
      }
    }
  }
  return table;
}

LimitsTable read_limits_file(const std::string& file_name) {
  std::ifstream in(file_name, std::ios::binary);
  if (!in) throw IoError("cannot open the limits file", file_name, "check the path");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw IoError("cannot read the limits file", file_name);
  return parse_limits(text.str(), file_name);
}

std::string limits_to_text(const LimitsTable& table) {
  nlohmann::json j = nlohmann::json::object();
  j["format"] = kLimitsFormat;
  j["version"] = kLimitsFormatVersion;
  j["defaults"] = row_to_json(table.defaults, false);
  j["tools"] = nlohmann::json::array();
  for (const ToolLimits& row : table.tools) j["tools"].push_back(row_to_json(row, true));
  return j.dump(2) + "\n";
}

void write_limits_file(const LimitsTable& table, const std::string& file_name) {
  table.validate(file_name);
  std::ofstream out(file_name, std::ios::binary | std::ios::trunc);
  if (!out) throw IoError("cannot write the limits file", file_name);
  out << limits_to_text(table);
  if (!out.flush()) throw IoError("cannot write the limits file", file_name);
}

}  // namespace drivecal::afc
