#pragma once
// Reading and writing the machine profile as JSON (docs/profile-format.md). Reading validates
// everything (Profile::validate plus the document's structure): a missing, mistyped or out-of-range
// field is an InputError whose `where` names the source and the field path, e.g.
//   profile.json: field 'axes.X.compensator.A[2]': row has 3 columns, expected 4
// Writing emits exactly the contract's keys plus drivecal's extensions, in the contract's order.

#include <nlohmann/json.hpp>
#include <string>

#include "drivecal/profile/profile.hpp"

namespace drivecal::profile {

struct ReadOptions {
  // Reject keys the format does not define (outside the free `provenance` objects). Off by default:
  // the contract lets other tools add fields, and a version-1 reader must accept them.
  bool reject_unknown_fields = false;
};

// From a parsed document; `source` names it in errors (a file name).
Profile profile_from_json(const nlohmann::json& document, const std::string& source,
                          const ReadOptions& options = {});
// From JSON text (syntax errors are InputError with the byte position).
Profile parse_profile(const std::string& text, const std::string& source,
                      const ReadOptions& options = {});
// From a file: IoError when it cannot be read, InputError when it is not a valid profile.
Profile read_profile_file(const std::string& file_name, const ReadOptions& options = {});

// A LuGre parameter set with the contract's `friction` keys, in their order (also virtual-tnc's
// machine file and truth table use them).
nlohmann::ordered_json friction_to_json(const physics::LuGreParameters& p);

// The document, keys in the contract's order. Validates first (InputError, source "profile").
nlohmann::ordered_json profile_to_json(const Profile& profile);
// Indented JSON text ending in a newline; numbers written so that they read back bit-exact.
std::string profile_to_text(const Profile& profile);
// Writes the file through a temporary in the same directory and a rename, so a reader never sees
// half a profile. IoError when it cannot be written.
void write_profile_file(const Profile& profile, const std::string& file_name);

// Writes a profile document's text through a temporary in the same directory and a rename, so a
// reader never sees half a file (write_profile_file; drivecal refit's document with extensions).
void write_profile_text(const std::string& text, const std::string& file_name);

}  // namespace drivecal::profile
