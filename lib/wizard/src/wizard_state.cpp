#include "drivecal/wizard/wizard_state.hpp"

#include <chrono>
#include <ctime>
#include <sstream>

#include "drivecal/capture/capture_writer.hpp"
#include "drivecal/core/error.hpp"
#include "drivecal/hdf5/support.hpp"

namespace drivecal::wizard {
namespace {

constexpr const char* kGroup = "wizard";

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + v[i];
  return s;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> v;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) v.push_back(item);
  }
  return v;
}

std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

hdf5::Handle open_file(const std::filesystem::path& path, unsigned flags) {
  hdf5::Handle fapl = hdf5::swmr_capable_fapl();
  return hdf5::file_handle(H5Fopen(path.c_str(), flags, fapl.get()));
}

}  // namespace

std::string next_wizard_step(const WizardState& state, const std::set<std::string>& skipped) {
  if (state.axes.empty()) return "connect";
  for (const auto& axis : state.axes) {
    const auto it = state.progress.find(axis);
    const AxisProgress p = it == state.progress.end() ? AxisProgress{} : it->second;
    if (p.sweep_run.empty() && !skipped.count("sweep " + axis)) return "sweep " + axis;
    if (p.impulse_run.empty() && !skipped.count("impulse " + axis)) return "impulse " + axis;
  }
  if (!state.fit_accepted) return "fit";
  if (!state.exported) return "export";
  if (!state.finished) return "monitor";
  return "finished";
}

std::string WizardState::next_step() const { return next_wizard_step(*this, {}); }

std::optional<WizardState> read_wizard_state(const std::filesystem::path& capture_file) {
  if (!std::filesystem::exists(capture_file)) return std::nullopt;
  hdf5::ErrorSilencer silence;
  hdf5::Handle file = open_file(capture_file, H5F_ACC_RDONLY);
  if (!file) {
    // A capture left marked open for writing by a killed writer: recover it, then read.
    { auto writer = capture::CaptureWriter::open(capture_file); }
    file = open_file(capture_file, H5F_ACC_RDONLY);
    if (!file) {
      throw IoError("cannot be opened: " + hdf5::last_hdf5_error(), capture_file.string());
    }
  }
  if (!hdf5::has_link(file.get(), kGroup)) return std::nullopt;
  const std::string where = capture_file.string() + ": /wizard";
  hdf5::Handle group = hdf5::group_handle(H5Gopen2(file.get(), kGroup, H5P_DEFAULT));
  if (!group) throw InputError("cannot be opened: " + hdf5::last_hdf5_error(), where);
  const auto heap = hdf5::GlobalHeapGuard::for_file(capture_file);
  const auto version = hdf5::read_integer_attribute(group.get(), "format_version", where);
  if (version != kWizardStateVersion) {
    throw InputError("format_version " + std::to_string(version) + " unknown", where,
                     "this drivecal knows version " + std::to_string(kWizardStateVersion));
  }
  auto text = [&](const char* name) {
    return hdf5::has_attribute(group.get(), name, where)
               ? hdf5::read_string_attribute(group.get(), name, where, heap)
               : std::string();
  };
  auto flag = [&](const char* name) {
    if (!hdf5::has_attribute(group.get(), name, where)) return false;
    const auto v = hdf5::read_integer_attribute(group.get(), name, where);
    if (v != 0 && v != 1) {
      throw InputError(std::string("attribute ") + name + " must be 0 or 1", where);
    }
    return v == 1;
  };
  WizardState state;
  state.control = text("control");
  state.host = text("host");
  if (hdf5::has_attribute(group.get(), "port", where)) {
    const auto port = hdf5::read_integer_attribute(group.get(), "port", where);
    if (port < 1 || port > 65535) throw InputError("attribute port must be 1..65535", where);
    state.port = static_cast<int>(port);
  }
  state.axes = split(text("axes"));
  for (const auto& axis : state.axes) {
    if (axis.size() != 1 || axis[0] < 'A' || axis[0] > 'Z') {
      throw InputError("attribute axes: '" + axis + "' is not an axis letter", where);
    }
    AxisProgress p;
    p.sweep_run = text(("sweep_run_" + axis).c_str());
    p.impulse_run = text(("impulse_run_" + axis).c_str());
    state.progress[axis] = p;
  }
  state.profile_file = text("profile_file");
  state.report_directory = text("report_directory");
  state.fit_accepted = flag("fit_accepted");
  state.exported = flag("exported");
  state.finished = flag("finished");
  state.updated_utc = text("updated_utc");
  return state;
}

void write_wizard_state(const std::filesystem::path& capture_file, WizardState state) {
  hdf5::ErrorSilencer silence;
  // Recovers a capture whose writer was killed, and refuses one being recorded.
  { auto writer = capture::CaptureWriter::open(capture_file); }
  hdf5::Handle file = open_file(capture_file, H5F_ACC_RDWR);
  if (!file) {
    throw IoError("cannot be opened for writing: " + hdf5::last_hdf5_error(),
                  capture_file.string());
  }
  const std::string where = capture_file.string() + ": /wizard";
  hdf5::Handle group = hdf5::has_link(file.get(), kGroup)
                           ? hdf5::group_handle(H5Gopen2(file.get(), kGroup, H5P_DEFAULT))
                           : hdf5::group_handle(H5Gcreate2(file.get(), kGroup, H5P_DEFAULT,
                                                           H5P_DEFAULT, H5P_DEFAULT));
  if (!group) throw IoError("cannot be created: " + hdf5::last_hdf5_error(), where);
  state.updated_utc = utc_now();
  const hid_t g = group.get();
  hdf5::write_integer_attribute(g, "format_version", kWizardStateVersion, where);
  hdf5::write_string_attribute(g, "control", state.control, where);
  hdf5::write_string_attribute(g, "host", state.host, where);
  hdf5::write_integer_attribute(g, "port", state.port, where);
  hdf5::write_string_attribute(g, "axes", join(state.axes), where);
  for (const auto& axis : state.axes) {
    const auto it = state.progress.find(axis);
    const AxisProgress p = it == state.progress.end() ? AxisProgress{} : it->second;
    hdf5::write_string_attribute(g, "sweep_run_" + axis, p.sweep_run, where);
    hdf5::write_string_attribute(g, "impulse_run_" + axis, p.impulse_run, where);
  }
  hdf5::write_string_attribute(g, "profile_file", state.profile_file, where);
  hdf5::write_string_attribute(g, "report_directory", state.report_directory, where);
  hdf5::write_integer_attribute(g, "fit_accepted", state.fit_accepted ? 1 : 0, where);
  hdf5::write_integer_attribute(g, "exported", state.exported ? 1 : 0, where);
  hdf5::write_integer_attribute(g, "finished", state.finished ? 1 : 0, where);
  hdf5::write_string_attribute(g, "next_step", state.next_step(), where);
  hdf5::write_string_attribute(g, "updated_utc", state.updated_utc, where);
  group.reset();
  if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0 || !file.close()) {
    throw IoError("cannot be written: " + hdf5::last_hdf5_error(), where);
  }
}

}  // namespace drivecal::wizard
