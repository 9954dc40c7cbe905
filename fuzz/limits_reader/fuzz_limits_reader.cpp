// libFuzzer target for the limits reader (docs/afc-limits.md, "Fuzzing"): every input is parsed
// as LIMITS.json text. The reader must answer with a LimitsTable or a drivecal::InputError, never
// crash, hang or throw anything else; a table it accepts must validate, write, and read back to
// the same rows (to 1e-9: the file spells overrides in percent).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "drivecal/afc/limits_io.hpp"
#include "drivecal/core/error.hpp"

namespace {

bool same(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(a)); }

bool same_row(const drivecal::afc::ToolLimits& a, const drivecal::afc::ToolLimits& b) {
  return a.tool == b.tool && a.quantity == b.quantity && a.reference_kind == b.reference_kind &&
         same(a.reference, b.reference) && same(a.min_override, b.min_override) &&
         same(a.max_override, b.max_override) && same(a.air_override, b.air_override) &&
         same(a.entry_override, b.entry_override) && same(a.entry_time_s, b.entry_time_s) &&
         a.overload_reaction == b.overload_reaction &&
         same(a.overload_delay_s, b.overload_delay_s) &&
         same(a.stop_floor_override, b.stop_floor_override) &&
         a.breakage_reaction == b.breakage_reaction && same(a.wear_limit_ratio, b.wear_limit_ratio);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  drivecal::afc::LimitsTable table;
  try {
    table = drivecal::afc::parse_limits(text, "fuzz");
  } catch (const drivecal::InputError&) {
    return 0;  // a rejected file: the expected answer to most inputs
  }
  // Accepted: it must be valid, and survive the writer.
  table.validate("fuzz");
  const std::string written = drivecal::afc::limits_to_text(table);
  const drivecal::afc::LimitsTable again = drivecal::afc::parse_limits(written, "fuzz-written");
  if (again.tools.size() != table.tools.size()) std::abort();
  if (!same_row(again.defaults, table.defaults)) std::abort();
  for (std::size_t i = 0; i < table.tools.size(); ++i) {
    if (!same_row(again.tools[i], table.tools[i])) std::abort();
    if (!same_row(again.for_tool(table.tools[i].tool), table.tools[i])) std::abort();
  }
  return 0;
}
