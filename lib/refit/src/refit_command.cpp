#include "drivecal/refit/refit_command.hpp"

#include <filesystem>

#include "drivecal/core/error.hpp"
#include "drivecal/profile/profile_io.hpp"

namespace drivecal::refit {
namespace {

bool same_file(const std::string& a, const std::string& b) {
  std::error_code error;
  return std::filesystem::exists(b, error) && std::filesystem::equivalent(a, b, error);
}

}  // namespace

int run_refit_command(const RefitCommand& command, std::ostream& out, std::ostream& err) {
  try {
    if (command.profile_file.empty()) {
      throw InputError("no profile file given", "-o", "name the profile to write, e.g. -o X.json");
    }
    if (same_file(command.capture_file, command.profile_file)) {
      throw InputError("the profile would overwrite the capture", command.profile_file,
                       "choose another -o file; recorded data is never overwritten");
    }
    RefitOptions options;
    options.axes = command.axes;
    options.sample_rate_hz = command.sample_rate_hz;
    const RefitResult result = refit_capture(command.capture_file, options);
    if (!command.quiet) out << result.summary_table();
    if (result.profile) {
      profile::write_profile_file(*result.profile, command.profile_file);
      if (!command.quiet) {
        out << "\nprofile written: " << command.profile_file << " (" << result.profile->axes.size()
            << " axes)\n";
      }
    }
    for (const auto& line : result.error_lines()) err << "drivecal refit: " << line << "\n";
    if (!result.profile) {
      err << "drivecal refit: no axis could be fitted; no profile written\n";
      return 1;
    }
    return result.all_ok() ? 0 : 1;
  } catch (const Error& e) {
    err << "drivecal refit: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    err << "drivecal refit: unexpected error: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace drivecal::refit
