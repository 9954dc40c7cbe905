#include "drivecal/refit/refit_command.hpp"

#include <glog/logging.h>

#include <filesystem>

#include "drivecal/core/error.hpp"
#include "drivecal/profile/profile_io.hpp"
#include "drivecal/report/axis_report.hpp"
#include "drivecal/report/report_index.hpp"

namespace drivecal::refit {
namespace {

// The report plots of every axis (docs/report.md); failures of one axis's plots are reported and
// do not stop the others. Returns false if any plot could not be written.
bool write_report(const RefitResult& result, const std::string& directory, std::ostream& out,
                  std::ostream& err) {
  bool ok = true;
  std::vector<std::pair<std::string, report::AxisReport>> axes;
  for (const auto& a : result.axes) {
    report::AxisReportInput input;
    input.axis = a.axis;
    input.sweep = a.sweep ? &*a.sweep : nullptr;
    input.frf = a.frf ? &*a.frf : nullptr;
    input.modal = a.modal ? &*a.modal : nullptr;
    input.compensator = a.compensator ? &*a.compensator : nullptr;
    try {
      axes.emplace_back(a.axis, report::write_axis_report(directory, input));
    } catch (const Error& e) {
      err << "drivecal refit: report of axis " << a.axis << ": " << e.what() << "\n";
      ok = false;
    }
  }
  try {
    report::write_report_index(directory, axes, "drivecal refit of " + result.capture_file);
  } catch (const Error& e) {
    err << "drivecal refit: report index: " << e.what() << "\n";
    return false;
  }
  std::size_t files = 0;
  for (const auto& [name, r] : axes) files += r.files.size();
  out << "report written: " << (std::filesystem::path(directory) / "index.md").string() << " ("
      << files << " plots)\n";
  return ok;
}

bool same_file(const std::string& a, const std::string& b) {
  std::error_code error;
  return std::filesystem::exists(b, error) && std::filesystem::equivalent(a, b, error);
}

}  // namespace

int run_refit_command(const RefitCommand& command, std::ostream& out, std::ostream& err) {
  // Ceres logs through glog; its warnings (e.g. a rank-deficient covariance, which the fits
  // already report as a parameter the data cannot tell) would reach the terminal unformatted.
  FLAGS_minloglevel = google::GLOG_ERROR;
  if (!google::IsGoogleLoggingInitialized()) google::InitGoogleLogging("drivecal");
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
    options.modal.refinement.fit_channel_delay = command.fit_channel_delay;
    for (const auto& [axis, text] : command.load_torque) {
      options.load_torque[axis] = LoadTorqueSetting::parse(text, "--load-torque " + axis);
    }
    const RefitResult result = refit_capture(command.capture_file, options);
    if (!command.quiet) out << result.summary_table();
    if (result.profile) {
      write_profile(result, command.profile_file);
      if (!command.quiet) {
        out << "\nprofile written: " << command.profile_file << " (" << result.profile->axes.size()
            << " axes)\n";
      }
    }
    bool report_ok = true;
    if (!command.report_directory.empty()) {
      report_ok = write_report(result, command.report_directory, out, err);
    }
    for (const auto& line : result.error_lines()) err << "drivecal refit: " << line << "\n";
    if (!result.profile) {
      err << "drivecal refit: no axis could be fitted; no profile written\n";
      return 1;
    }
    return result.all_ok() && report_ok ? 0 : 1;
  } catch (const Error& e) {
    err << "drivecal refit: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    err << "drivecal refit: unexpected error: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace drivecal::refit
