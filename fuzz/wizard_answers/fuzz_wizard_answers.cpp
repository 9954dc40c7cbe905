// libFuzzer target for the wizard's answers file (docs/wizard.md, "Answers file"): every input is
// parsed as a file's text. The parser must answer with Answers or a drivecal::InputError naming
// the line, never crash, hang or throw anything else; every id it accepts is well formed and
// answers at least once.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "drivecal/core/error.hpp"
#include "drivecal/wizard/answers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    drivecal::wizard::Answers answers = drivecal::wizard::Answers::parse(text, "fuzz");
    for (const std::string& id : answers.unused()) {
      if (!drivecal::wizard::Answers::is_valid_id(id)) std::abort();
      if (!answers.next(id)) std::abort();
      if (answers.line_of(id) < 1) std::abort();
    }
    if (!answers.unused().empty()) std::abort();  // every id was asked once above
  } catch (const drivecal::InputError& e) {
    if (std::string(e.what()).rfind("fuzz", 0) != 0) std::abort();  // names the source
  }
  return 0;
}
