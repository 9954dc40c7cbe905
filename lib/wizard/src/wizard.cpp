#include "drivecal/wizard/wizard.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>
#include <sstream>

#include "drivecal/acquire/datasheet.hpp"
#include "drivecal/acquire/local_virtual_tnc.hpp"
#include "drivecal/capture/capture_reader.hpp"
#include "drivecal/capture/capture_writer.hpp"
#include "drivecal/capture/run_kind.hpp"
#include "drivecal/core/error.hpp"
#include "drivecal/core/number_text.hpp"
#include "drivecal/frf/frf_estimator.hpp"
#include "drivecal/lsv2client/client.hpp"
#include "drivecal/profile/profile_io.hpp"
#include "drivecal/refit/refit_command.hpp"
#include "live_impulse.hpp"

namespace drivecal::wizard {
namespace fs = std::filesystem;

namespace {

// What the connect step learnt about the control.
struct ControlInfo {
  std::string identity;
  bool local = false;
  std::vector<std::string> axes;  // linear feed axes the control displays
  // Machine-parameter values per axis and datasheet field (absent where the control has none).
  std::map<std::string, std::map<std::string, double>> datasheet;
  std::map<std::string, std::pair<double, double>> travel_mm;  // (min, max) where known
};

const char* const kFields[3] = {"torque_constant_Nm_per_A", "screw_lead_mm", "efficiency"};
const char* const kFieldIds[3] = {"kt", "lead", "efficiency"};
const char* const kFieldText[3] = {"motor torque constant K_t, N·m/A", "ball-screw lead, mm",
                                   "drive efficiency η (0 < η ≤ 1)"};
const double kFieldMin[3] = {1e-6, 1e-3, 1e-3};
const double kFieldMax[3] = {1e4, 1e4, 1.0};

std::string join(const std::vector<std::string>& v, const char* separator = ",") {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? separator : "") + v[i];
  return s;
}

std::string number_text(double v) {
  char text[64];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

bool is_axis_letter(const std::string& a) { return a.size() == 1 && a[0] >= 'A' && a[0] <= 'Z'; }

// The linear feed axes among the displayed ones (not rotary A/B/C, not the spindle S).
bool is_linear_axis(const std::string& a) {
  return a == "X" || a == "Y" || a == "Z" || a == "U" || a == "V" || a == "W";
}

std::optional<std::string> machine_parameter(lsv2client::Client& control, const std::string& name) {
  try {
    return control.read_machine_parameter(name);
  } catch (const Error&) {
    return std::nullopt;  // the control has no such parameter
  }
}

ControlInfo probe_control(const acquire::ControlTarget& target, std::ostream& out) {
  ControlInfo info;
  std::unique_ptr<acquire::LocalVirtualTnc> local;
  std::string host = target.host;
  std::uint16_t port = target.port;
  if (host.empty()) {
    out << "No control address given: starting a local virtual-tnc (a simulated machining "
           "centre with a Heidenhain-style control) to commission";
    acquire::LocalVirtualTncOptions o;
    o.machine_file = target.local_machine_file;
    local = std::make_unique<acquire::LocalVirtualTnc>(o);
    host = local->host();
    port = static_cast<std::uint16_t>(local->lsv2_port());
    out << " (" << host << ":" << port << "). Each recording starts its own, and its simulated "
        << "operator presses cycle start and swings the hammer.\n";
    info.local = true;
  }
  lsv2client::ClientOptions options;
  options.timeout_s = target.timeout_s;
  lsv2client::Client control(options);
  control.connect(host, port);
  const auto& v = control.versions();
  info.identity = v.control + " (NC " + v.nc_software + ")";
  for (const auto& p : control.axes_positions()) {
    if (is_linear_axis(p.axis)) info.axes.push_back(p.axis);
  }
  int index = 0;
  for (const auto& axis : info.axes) {
    for (const char* field : kFields) {
      if (auto text = machine_parameter(control, acquire::datasheet_parameter_name(axis, field))) {
        if (auto value = parse_finite_number(*text)) info.datasheet[axis][field] = *value;
      }
    }
    const auto hi = machine_parameter(control, "910." + std::to_string(index));
    const auto lo = machine_parameter(control, "920." + std::to_string(index));
    if (hi && lo) {
      const auto h = parse_finite_number(*hi), l = parse_finite_number(*lo);
      if (h && l) info.travel_mm[axis] = {*l, *h};
    }
    ++index;
  }
  control.disconnect();
  return info;
}

fs::path with_suffix(const std::string& capture_file, const std::string& suffix) {
  fs::path p(capture_file);
  return p.parent_path() / (p.stem().string() + suffix);
}

std::string line_start(const Terminal& terminal) { return terminal.colour() ? "\r\033[K" : ""; }

enum class StepOutcome { kDone, kSkipped, kStop, kInterrupted };

class Wizard {
 public:
  Wizard(const WizardOptions& options, Terminal& terminal)
      : options_(options), t_(terminal), out_(terminal.out()), style_{terminal.colour()} {}

  int run();

 private:
  void heading(const std::string& title, const std::string& what) {
    out_ << "\n" << style_.step("== " + title + " ==") << "\n" << what << "\n";
  }
  void save() { write_wizard_state(options_.capture_file, state_); }
  void print_gate(const GateResult& gate) {
    for (const auto& n : gate.notes) out_ << "  " << style_.good("ok") << "  " << n << "\n";
    for (const auto& p : gate.problems) out_ << "  " << style_.bad("!!") << "  " << p << "\n";
  }
  acquire::ControlTarget target_for(double sim_speed) const {
    acquire::ControlTarget target = options_.target;
    target.host = state_.host;
    target.port = static_cast<std::uint16_t>(state_.port);
    if (target.host.empty() && sim_speed != 1.0) {
      target.local_arguments = {"--realtime-factor", number_text(sim_speed)};
    }
    return target;
  }

  StepOutcome connect_and_identify();
  StepOutcome datasheet_step(const ControlInfo& info, const std::string& machine);
  void spindle_datasheet(const profile::Profile& profile);
  StepOutcome sweep_step(const std::string& axis);
  StepOutcome impulse_step(const std::string& axis);
  StepOutcome fit_step();
  StepOutcome export_step();
  StepOutcome monitor_step();
  void offer_redo();
  StepOutcome add_axes(const std::vector<std::string>& added);
  // Runs one recording; the outcome and the summary (if a run was recorded).
  std::optional<acquire::CaptureSummary> record(const acquire::CaptureJob& job, double sim_speed,
                                                const acquire::CaptureObserver* observer,
                                                const std::string& id_prefix, int attempt,
                                                StepOutcome& outcome);

  const WizardOptions& options_;
  Terminal& t_;
  std::ostream& out_;
  Style style_;
  WizardState state_;
  std::set<std::string> skipped_;
  std::string redo_axis_;  // fit step: the impulse test to record again
};

StepOutcome Wizard::connect_and_identify() {
  heading("Connect",
          "The wizard connects to the control over LSV-2, reads its identity, its axes "
          "and the machine parameters it offers. Nothing moves.");
  const std::string default_host = options_.target.host.empty() ? "local" : options_.target.host;
  ControlInfo info;
  for (int attempt = 0;; ++attempt) {
    const std::string host =
        ask(t_, Prompt{"connect.host",
                       "Address of the control ('local': a simulated machine here)",
                       default_host,
                       {}});
    acquire::ControlTarget target = options_.target;
    target.host = host == "local" ? "" : host;
    try {
      info = probe_control(target, out_);
      state_.host = target.host;
      state_.port = target.port;
      break;
    } catch (const Error& e) {
      out_ << style_.bad("Cannot reach the control: ") << e.what() << "\n"
           << "  Check the network cable and address, that the control's LSV-2 (DNC) interface "
              "is enabled, and the port (--port, default 19000).\n";
      if (!confirm(t_, "connect.retry", "Try again?", attempt + 1 < options_.max_attempts)) {
        throw;
      }
    }
  }
  out_ << "Connected: " << style_.bold(info.identity) << (info.local ? " [local virtual-tnc]" : "")
       << "\n";
  state_.control = info.identity;

  heading("Identify",
          "The axes the control shows, with their travel where its machine "
          "parameters give it:");
  for (const auto& axis : info.axes) {
    out_ << "  " << axis;
    const auto it = info.travel_mm.find(axis);
    if (it != info.travel_mm.end()) {
      out_ << "  travel " << number_text(it->second.first) << " .. "
           << number_text(it->second.second) << " mm";
    }
    out_ << "\n";
  }
  std::vector<std::string> defaults = options_.axes.empty() ? info.axes : options_.axes;
  const std::string answer =
      ask(t_, Prompt{"identify.axes", "Axes to commission (comma-separated)", join(defaults), {}},
          [&](const std::string& a) -> std::string {
            std::stringstream in(a);
            int n = 0;
            for (std::string axis; std::getline(in, axis, ',');) {
              if (axis.empty()) continue;
              if (std::find(info.axes.begin(), info.axes.end(), axis) == info.axes.end()) {
                return "the control has no axis '" + axis + "' (it has " + join(info.axes) + ")";
              }
              ++n;
            }
            return n == 0 ? "name at least one axis" : "";
          });
  std::vector<std::string> axes;
  std::stringstream in(answer);
  for (std::string axis; std::getline(in, axis, ',');) {
    if (!axis.empty() && std::find(axes.begin(), axes.end(), axis) == axes.end()) {
      axes.push_back(axis);
    }
  }
  std::string machine = info.identity;
  if (!fs::exists(options_.capture_file)) {
    machine = ask(
        t_,
        Prompt{"identify.machine", "Name of the machine (kept in the capture)", info.identity, {}});
  }
  state_.axes = axes;
  return datasheet_step(info, machine);
}

StepOutcome Wizard::datasheet_step(const ControlInfo& info, const std::string& machine) {
  heading("Datasheet",
          "Per axis the motor torque constant K_t, the ball-screw lead and the drive "
          "efficiency (from the drive's and the axis's datasheets). Defaults come "
          "from the control's machine parameters where it offers them.");
  std::map<std::string, capture::AxisParameters> existing;
  if (fs::exists(options_.capture_file)) {
    const auto capture = capture::read_capture(options_.capture_file);
    for (const auto& [axis, p] : capture.axes) existing[axis] = p;
  }
  std::map<std::string, capture::AxisParameters> values;
  for (const auto& axis : state_.axes) {
    const auto it = existing.find(axis);
    if (it != existing.end()) {
      out_ << "  " << axis << ": K_t " << number_text(it->second.torque_constant_Nm_per_A)
           << " N·m/A, lead " << number_text(it->second.screw_lead_mm) << " mm, efficiency "
           << number_text(it->second.efficiency)
           << " (already in the capture; runs were recorded with them)\n";
      continue;
    }
    double v[3] = {0, 0, 0};
    for (int f = 0; f < 3; ++f) {
      std::optional<std::string> def;
      const auto a = info.datasheet.find(axis);
      if (a != info.datasheet.end()) {
        const auto k = a->second.find(kFields[f]);
        if (k != a->second.end()) def = number_text(k->second);
      }
      const std::string answer =
          ask(t_,
              Prompt{"datasheet." + axis + "." + kFieldIds[f],
                     "Axis " + axis + ": " + kFieldText[f] + (def ? " [control]" : ""),
                     def,
                     {}},
              [&](const std::string& text) -> std::string {
                const auto x = parse_finite_number(text);
                if (!x) return "'" + text + "' is not a number";
                if (!(*x >= kFieldMin[f] && *x <= kFieldMax[f])) {
                  return "must be within " + number_text(kFieldMin[f]) + " .. " +
                         number_text(kFieldMax[f]);
                }
                return "";
              });
      v[f] = *parse_finite_number(answer);
    }
    capture::AxisParameters p{v[0], v[1], v[2]};
    p.validate(axis);
    values[axis] = p;
  }
  if (!fs::exists(options_.capture_file)) {
    auto writer = capture::CaptureWriter::create(options_.capture_file, machine, values);
    out_ << "Created the capture " << options_.capture_file << "\n";
  } else if (!values.empty()) {
    auto writer = capture::CaptureWriter::open(options_.capture_file);
    for (const auto& [axis, p] : values) writer.set_axis(axis, p);
  }
  save();
  return StepOutcome::kDone;
}

std::optional<acquire::CaptureSummary> Wizard::record(const acquire::CaptureJob& job,
                                                      double sim_speed,
                                                      const acquire::CaptureObserver* observer,
                                                      const std::string& id_prefix, int attempt,
                                                      StepOutcome& outcome) {
  outcome = StepOutcome::kDone;
  try {
    const auto summary = acquire::run_capture(target_for(sim_speed), job, out_, observer);
    if (acquire::stop_request().load() || summary.stop_reason.rfind("interrupted", 0) == 0) {
      out_ << "\n"
           << style_.warn("Interrupted.") << " The run '" << summary.run << "' is kept in "
           << options_.capture_file << " (marked incomplete); nothing recorded is lost.\n";
      acquire::stop_request().store(false);
      const std::string a = ask(t_, Prompt{id_prefix + ".interrupted",
                                           "Record this step again, or stop here?",
                                           "stop",
                                           {"redo", "stop"}});
      outcome = a == "redo" ? StepOutcome::kSkipped : StepOutcome::kInterrupted;
      return std::nullopt;
    }
    return summary;
  } catch (const Error& e) {
    out_ << "\n" << style_.bad("The recording failed: ") << e.what() << "\n";
    if (acquire::stop_request().load()) {
      outcome = StepOutcome::kInterrupted;
      return std::nullopt;
    }
    const bool again = confirm(t_, id_prefix + ".failed", "Try this step again?",
                               attempt + 1 < options_.max_attempts);
    if (!again) throw;
    outcome = StepOutcome::kSkipped;  // the caller records again
    return std::nullopt;
  }
}

StepOutcome Wizard::sweep_step(const std::string& axis) {
  const std::string id = "sweep." + axis;
  for (int attempt = 0;; ++attempt) {
    heading("Sweep of " + axis,
            "drivecal generates the sweep program SWEEP" + axis +
                ".I (constant-velocity plateaus both ways, acceleration ramps and small "
                "reversals for the pre-sliding friction), uploads it to the control and records "
                "the drive signals on the scope while it runs.\n" +
                (state_.host.empty()
                     ? "The local virtual-tnc's simulated operator selects the program and "
                       "presses cycle start."
                     : "At the machine: when asked, select the program in program run (full "
                       "sequence), feed override at 100 %, and press NC start.") +
                "\n" + style_.warn("The " + axis + " axis will move over its travel: keep clear."));
    const std::string go = ask(
        t_,
        Prompt{id + ".start", "Move the " + axis + " axis now?", "yes", {"yes", "skip", "quit"}});
    if (go == "skip") {
      out_ << "Skipped: the fit of " << axis << " needs this sweep; run the wizard again for it.\n";
      return StepOutcome::kSkipped;
    }
    if (go == "quit") return StepOutcome::kStop;
    acquire::CaptureJob job;
    job.kind = capture::RunKind::kSweep;
    job.axis = axis;
    job.output_file = options_.capture_file;
    job.interval_us = options_.sweep_interval_us;
    const auto axes = capture::read_capture(options_.capture_file).axes;
    const auto& p = axes.at(axis);
    job.datasheet.torque_constant_Nm_per_A = p.torque_constant_Nm_per_A;
    job.datasheet.screw_lead_mm = p.screw_lead_mm;
    job.datasheet.efficiency = p.efficiency;
    acquire::CaptureObserver observer;
    bool header = false;
    observer.on_plateau = [&](const acquire::PlateauSummary& s, std::size_t index,
                              std::size_t count) {
      if (!header) {
        out_ << line_start(t_) << "  plateau  dir  planned rad/s  measured rad/s  current A  "
             << "std A  samples\n";
        header = true;
      }
      char text[200];
      std::snprintf(text, sizeof text, "  %3zu/%-3zu  %s  %13.3f  %14.3f  %9.4f  %5.4f  %7zu",
                    index + 1, count, s.direction > 0 ? " + " : " - ", s.nominal_velocity_rad_per_s,
                    s.mean_velocity_rad_per_s, s.mean_current_A, s.std_current_A, s.samples);
      out_ << line_start(t_) << (s.samples == 0 ? style_.bad(text) : std::string(text)) << "\n"
           << std::flush;
    };
    StepOutcome outcome;
    const auto summary = record(job, options_.sweep_sim_speed, &observer, id, attempt, outcome);
    if (!summary) {
      if (outcome == StepOutcome::kSkipped) continue;  // redo
      return outcome;
    }
    summary->print(out_);
    const GateResult gate = judge_sweep(*summary, options_.gates);
    print_gate(gate);
    const bool redo_default = !gate.passed && attempt + 1 < options_.max_attempts;
    const std::string a = ask(t_, Prompt{id + ".accept",
                                         "Accept this sweep, or record it again?",
                                         std::string(redo_default ? "redo" : "accept"),
                                         {"accept", "redo", "quit"}});
    if (a == "redo") continue;
    state_.progress[axis].sweep_run = summary->run;
    save();
    out_ << "Sweep of " << axis << " accepted: run '" << summary->run << "'.\n";
    return a == "quit" ? StepOutcome::kStop : StepOutcome::kDone;
  }
}

StepOutcome Wizard::impulse_step(const std::string& axis) {
  const std::string id = "impulse." + axis;
  for (int attempt = 0;; ++attempt) {
    char feed[64];
    std::snprintf(feed, sizeof feed, "F%.0f mm/min", options_.traverse_feed_mm_per_min);
    heading("Impulse test of " + axis,
            "drivecal uploads a traverse program IMPULSE" + axis + ".I that moves the " + axis +
                " axis back and forth at " + feed +
                " and records while the hammer hits the "
                "table " +
                std::to_string(options_.hits) +
                " times (hits on the moving axis: at standstill stiction carries part of each "
                "blow). Each hit is judged as soon as its response is recorded.\n" +
                (state_.host.empty()
                     ? "The local virtual-tnc's simulated operator starts the program and swings "
                       "the hammer."
                     : "At the machine: select the program, press NC start, then hit the table "
                       "along the axis, close to the nut, about 2 s apart, while it traverses at "
                       "constant feed, not near the reversals.") +
                "\n" + style_.warn("The " + axis + " axis will move: keep clear of the table."));
    const std::string go = ask(
        t_,
        Prompt{id + ".start", "Move the " + axis + " axis now?", "yes", {"yes", "skip", "quit"}});
    if (go == "skip") {
      out_ << "Skipped: the fit of " << axis << " needs this test; run the wizard again for it.\n";
      return StepOutcome::kSkipped;
    }
    if (go == "quit") return StepOutcome::kStop;
    acquire::CaptureJob job;
    job.kind = capture::RunKind::kImpulse;
    job.axis = axis;
    job.output_file = options_.capture_file;
    job.interval_us = options_.impulse_interval_us;
    job.hits = options_.hits;
    job.traverse_feed_mm_per_min = options_.traverse_feed_mm_per_min;
    const auto axes = capture::read_capture(options_.capture_file).axes;
    const auto& p = axes.at(axis);
    job.datasheet.torque_constant_Nm_per_A = p.torque_constant_Nm_per_A;
    job.datasheet.screw_lead_mm = p.screw_lead_mm;
    job.datasheet.efficiency = p.efficiency;
    LiveImpulseView live(axis, p, t_, options_.gates);
    const acquire::CaptureObserver observer = live.observer();
    StepOutcome outcome;
    const auto summary = record(job, options_.impulse_sim_speed, &observer, id, attempt, outcome);
    if (!summary) {
      if (outcome == StepOutcome::kSkipped) continue;
      return outcome;
    }
    summary->print(out_);
    // The coherence over the whole record, with the same rules as the fit.
    std::optional<CoherenceCheck> coherence;
    try {
      const auto capture = capture::read_capture(options_.capture_file);
      const auto result = frf::estimate_frf(capture.run(summary->run), p);
      coherence = check_coherence(result.frf.frequency_hz, result.frf.coherence,
                                  result.max_frequency_hz, options_.gates);
    } catch (const Error& e) {
      out_ << "  FRF: " << e.what() << "\n";
    }
    const GateResult gate = judge_impulse(*summary, options_.hits, coherence, options_.gates);
    print_gate(gate);
    const bool redo_default = !gate.passed && attempt + 1 < options_.max_attempts;
    const std::string a = ask(t_, Prompt{id + ".accept",
                                         "Accept this impulse test, or record it again?",
                                         std::string(redo_default ? "redo" : "accept"),
                                         {"accept", "redo", "quit"}});
    if (a == "redo") continue;
    state_.progress[axis].impulse_run = summary->run;
    save();
    out_ << "Impulse test of " << axis << " accepted: run '" << summary->run << "'.\n";
    return a == "quit" ? StepOutcome::kStop : StepOutcome::kDone;
  }
}

StepOutcome Wizard::fit_step() {
  heading("Fit",
          "drivecal refit identifies per axis the inertia and the friction from the "
          "sweep, the disturbance FRF from the hits, its modes, and designs the Kalman "
          "compensator (docs/refit.md); the report holds the plots. Nothing moves.");
  const std::string profile_default =
      options_.profile_file.empty()
          ? (state_.profile_file.empty() ? with_suffix(options_.capture_file, ".json").string()
                                         : state_.profile_file)
          : options_.profile_file;
  const std::string report_default =
      options_.report_directory.empty()
          ? (state_.report_directory.empty()
                 ? with_suffix(options_.capture_file, "-report").string()
                 : state_.report_directory)
          : options_.report_directory;
  refit::RefitCommand command;
  command.capture_file = options_.capture_file;
  command.profile_file = ask(t_, Prompt{"fit.profile", "Profile to write", profile_default, {}});
  command.report_directory =
      ask(t_, Prompt{"fit.report", "Directory for the report plots", report_default, {}});
  for (const auto& axis : state_.axes) {
    const auto it = state_.progress.find(axis);
    if (it != state_.progress.end() && !it->second.sweep_run.empty() &&
        !it->second.impulse_run.empty()) {
      command.axes.insert(axis);
    }
  }
  if (command.axes.empty()) {
    out_ << style_.bad("No axis has both a sweep and an impulse test yet: nothing to fit.") << "\n";
    return StepOutcome::kStop;
  }
  for (const auto& axis : command.axes) {
    const std::string where = "fit.load_torque." + axis;
    const std::string load = ask(
        t_,
        Prompt{where,
               "Axis " + axis +
                   ": constant load torque in N·m at the motor, e.g. the net weight of a vertical "
                   "axis after its counterbalance (auto: estimated when the sweep shows one; none; "
                   "or the known value)",
               "auto",
               {}},
        [&](const std::string& text) -> std::string {
          try {
            refit::LoadTorqueSetting::parse(text, where);
          } catch (const Error& e) {
            return e.what();
          }
          return "";
        });
    if (load != "auto") command.load_torque[axis] = load;
  }
  out_ << "Fitting " << join({command.axes.begin(), command.axes.end()}, ", ") << " ...\n"
       << std::flush;
  const int status = refit::run_refit_command(command, out_, out_);
  state_.profile_file = command.profile_file;
  state_.report_directory = command.report_directory;
  if (!fs::exists(command.profile_file)) {
    out_ << style_.bad("No profile was written.") << "\n";
    save();
    const bool again =
        confirm(t_, "fit.redo_impulse", "Record the impulse tests again and fit once more?", false);
    if (!again) return StepOutcome::kStop;
    for (const auto& axis : command.axes) state_.progress[axis].impulse_run.clear();
    save();
    return StepOutcome::kDone;
  }
  // The bandwidth of each axis against the target.
  std::vector<std::string> below;
  bool all_pass = status == 0;
  try {
    std::ifstream in(command.profile_file);
    const nlohmann::json profile = nlohmann::json::parse(in);
    out_ << "\nCompensated bandwidth against the "
         << number_text(options_.gates.target_bandwidth_hz) << " Hz target:\n";
    for (const auto& axis : command.axes) {
      if (!profile["axes"].contains(axis)) {
        out_ << "  " << style_.bad("!!") << "  axis " << axis << ": not fitted (see above)\n";
        below.push_back(axis);
        all_pass = false;
        continue;
      }
      const auto& v = profile["axes"][axis]["validation"];
      const double fit_hz = v.value("bandwidth_hz", 0.0);
      std::optional<double> measured;
      if (v.contains("measured_bandwidth_hz")) measured = v["measured_bandwidth_hz"].get<double>();
      const GateResult gate = judge_bandwidth(axis, fit_hz, measured, options_.gates);
      print_gate(gate);
      if (!gate.passed) {
        below.push_back(axis);
        all_pass = false;
      }
    }
  } catch (const std::exception& e) {
    out_ << style_.bad("The profile cannot be read: ") << e.what() << "\n";
    all_pass = false;
  }
  // The plots of the report.
  std::error_code error;
  if (fs::is_directory(command.report_directory, error)) {
    std::vector<std::string> plots;
    for (const auto& entry : fs::directory_iterator(command.report_directory, error)) {
      if (entry.path().extension() == ".png") plots.push_back(entry.path().string());
    }
    std::sort(plots.begin(), plots.end());
    out_ << "\nReport plots (" << (fs::path(command.report_directory) / "index.md").string()
         << "):\n";
    for (const auto& p : plots) out_ << "  " << p << "\n";
  }
  save();
  const std::string a =
      ask(t_, Prompt{"fit.accept",
                     all_pass ? "Accept the fit?"
                              : "Accept the fit as it is, or redo the impulse test of an axis?",
                     "accept",
                     {"accept", "redo", "quit"}});
  if (a == "quit") return StepOutcome::kStop;
  if (a == "redo") {
    std::vector<std::string> choices(command.axes.begin(), command.axes.end());
    const std::string axis =
        ask(t_, Prompt{"fit.redo_axis", "Impulse test of which axis?",
                       below.empty() ? choices.front() : below.front(), choices});
    state_.progress[axis].impulse_run.clear();
    save();
    return StepOutcome::kDone;
  }
  state_.fit_accepted = true;
  save();
  return StepOutcome::kDone;
}

StepOutcome Wizard::export_step() {
  heading("Export",
          "The profile is checked as drivecal-monitor reads it and written where it "
          "will be used.");
  if (!fs::exists(state_.profile_file)) {
    out_ << style_.warn("The profile " + state_.profile_file + " is gone: fitting again.") << "\n";
    state_.fit_accepted = false;
    save();
    return StepOutcome::kDone;
  }
  const profile::Profile profile = profile::read_profile_file(state_.profile_file);
  std::vector<std::string> axes;
  for (const auto& [axis, a] : profile.axes) axes.push_back(axis);
  out_ << "  " << state_.profile_file << ": axes " << join(axes, ", ") << ", sample rate "
       << number_text(profile.sample_rate_hz) << " Hz\n";
  std::vector<std::string> missing;
  for (const char* axis : {"X", "Y", "Z"}) {
    if (!profile.axes.count(axis)) missing.emplace_back(axis);
  }
  if (!missing.empty()) {
    out_ << "  " << style_.warn("!!") << "  drivecal-monitor needs X, Y and Z; this profile lacks "
         << join(missing, ", ") << ": run the wizard again on " << options_.capture_file
         << " with --axes X,Y,Z to add them.\n";
  }
  spindle_datasheet(profile);
  const std::string target =
      ask(t_, Prompt{"export.profile", "Export the profile to", state_.profile_file, {}});
  if (fs::absolute(target) != fs::absolute(state_.profile_file)) {
    if (fs::exists(target) &&
        !confirm(t_, "export.overwrite", target + " exists: replace it?", false)) {
      return StepOutcome::kStop;
    }
    // The refit's document holds more than the profile struct (measured bandwidths): copy it.
    fs::copy_file(state_.profile_file, target + ".tmp", fs::copy_options::overwrite_existing);
    fs::rename(target + ".tmp", target);
    state_.profile_file = target;
  }
  out_ << "Profile exported: " << style_.bold(state_.profile_file) << "\n";
  state_.exported = true;
  save();
  return StepOutcome::kDone;
}

// The spindle drive's datasheet values, the profile's optional `spindle` section
// (docs/profile-format.md): without them drivecal-monitor estimates no spindle torque unless its
// command line gives them, and the breakage detector has the forces only.
void Wizard::spindle_datasheet(const profile::Profile& profile) {
  if (profile.spindle) {
    out_ << "  spindle: K_t,s " << number_text(profile.spindle->torque_constant_Nm_per_A)
         << " N·m/A"
         << (profile.spindle->inertia_kgm2
                 ? ", J_s " + number_text(*profile.spindle->inertia_kgm2) + " kg·m²"
                 : std::string())
         << " (already in the profile)\n";
    return;
  }
  constexpr double kLargestDatasheetValue = 1e4;  // the profile reader's limit
  const auto number_or_none = [&](const std::string& text) -> std::string {
    std::string lower = text;
    for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (lower == "none") return "";
    const auto x = parse_finite_number(text);
    if (!x) return "'" + text + "' is neither a number nor 'none'";
    if (!(*x > 0.0 && *x <= kLargestDatasheetValue)) {
      return "must be within (0, " + number_text(kLargestDatasheetValue) + "]";
    }
    return "";
  };
  const std::string kt = ask(t_,
                             Prompt{"export.spindle_kt",
                                    "Spindle motor torque constant K_t,s in N·m/A (datasheet; "
                                    "none: no spindle torque in the monitor)",
                                    "none",
                                    {}},
                             number_or_none);
  const auto kt_value = parse_finite_number(kt);
  if (!kt_value) return;
  const std::string js =
      ask(t_,
          Prompt{"export.spindle_inertia",
                 "Spindle inertia J_s in kg·m² (rotor, spindle, holder and tool; none: the "
                 "acceleration torque stays in the estimate)",
                 "none",
                 {}},
          number_or_none);
  std::ifstream in(state_.profile_file);
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::ordered_json document = nlohmann::ordered_json::parse(text.str());
  nlohmann::ordered_json spindle = {{"torque_constant_Nm_per_A", *kt_value}};
  if (const auto j = parse_finite_number(js)) spindle["inertia_kgm2"] = *j;
  document["spindle"] = spindle;
  const std::string updated = document.dump(2) + "\n";
  profile::parse_profile(updated, state_.profile_file);  // what the monitor will read
  profile::write_profile_text(updated, state_.profile_file);
  out_ << "  spindle section added to " << state_.profile_file << "\n";
}

StepOutcome Wizard::monitor_step() {
  heading("Monitor",
          "drivecal-monitor follows the machine on a virtual process file (made by "
          "drivecal virtual from the part program) with this profile.");
  const std::string process =
      ask(t_, Prompt{"monitor.process", "Process file of the part to monitor", "pocket.h5", {}});
  if (!fs::exists(process)) {
    out_ << "Make the process file first, e.g.:\n  drivecal virtual datasets/parts/pocket.nc "
            "--material Al7075-T6 --stock 0,0,-30,120,80,0 -o "
         << shell_quote(process) << "\n";
  }
  out_ << "Start monitoring with:\n  "
       << style_.bold(
              monitor_command(state_.profile_file, process, state_.host, options_.target.port))
       << "\n";
  state_.finished = true;
  save();
  out_ << style_.good("Commissioning finished.") << " Everything is in " << options_.capture_file
       << ".\n";
  return StepOutcome::kDone;
}

StepOutcome Wizard::add_axes(const std::vector<std::string>& added) {
  heading("Connect", "Adding axis " + join(added, ", ") +
                         " to this capture: the wizard reads the control's identity and machine "
                         "parameters again. Nothing moves.");
  acquire::ControlTarget target = options_.target;
  target.host = state_.host;
  target.port = static_cast<std::uint16_t>(state_.port);
  const ControlInfo info = probe_control(target, out_);
  out_ << "Connected: " << style_.bold(info.identity) << (info.local ? " [local virtual-tnc]" : "")
       << "\n";
  for (const auto& axis : added) {
    if (std::find(info.axes.begin(), info.axes.end(), axis) == info.axes.end()) {
      throw InputError("the control has no axis '" + axis + "'", "option --axes",
                       "it has " + join(info.axes));
    }
    state_.axes.push_back(axis);
  }
  state_.fit_accepted = state_.exported = state_.finished = false;
  return datasheet_step(info, state_.control);
}

void Wizard::offer_redo() {
  std::vector<std::string> choices{"nothing"};
  for (const auto& axis : state_.axes) {
    choices.push_back("sweep-" + axis);
    choices.push_back("impulse-" + axis);
  }
  choices.push_back("fit");
  out_ << "This capture is commissioned: profile " << state_.profile_file << ".\n";
  const std::string a = ask(t_, Prompt{"resume.redo", "Redo a step?", "nothing", choices});
  if (a == "nothing") return;
  if (a.rfind("sweep-", 0) == 0) state_.progress[a.substr(6)].sweep_run.clear();
  if (a.rfind("impulse-", 0) == 0) state_.progress[a.substr(8)].impulse_run.clear();
  state_.fit_accepted = false;
  state_.exported = false;
  state_.finished = false;
  save();
}

int Wizard::run() {
  options_.validate();
  acquire::stop_request().store(false);
  acquire::install_stop_handlers();
  out_ << style_.step("drivecal wizard") << ": commissioning with the capture "
       << options_.capture_file << "\n";
  if (auto stored = read_wizard_state(options_.capture_file)) {
    state_ = *stored;
    const auto capture = capture::read_capture(options_.capture_file);
    out_ << "Resuming (saved " << state_.updated_utc << "): control " << state_.control << " at "
         << (state_.host.empty() ? std::string("a local virtual-tnc") : state_.host) << ", axes "
         << join(state_.axes) << "\n";
    for (const auto& note : reconcile_state(state_, capture)) out_ << "  " << note << "\n";
    if (!options_.target.host.empty()) {
      state_.host = options_.target.host;
      state_.port = options_.target.port;
    }
    std::vector<std::string> added;
    for (const auto& axis : options_.axes) {
      if (std::find(state_.axes.begin(), state_.axes.end(), axis) == state_.axes.end()) {
        added.push_back(axis);
      }
    }
    if (!added.empty() && !state_.axes.empty()) {
      add_axes(added);
    } else if (state_.finished) {
      offer_redo();
    }
  } else if (fs::exists(options_.capture_file)) {
    out_ << "The capture exists but has no wizard progress: its runs stay, the wizard adds its "
            "own.\n";
  }
  while (true) {
    const std::string step = next_wizard_step(state_, skipped_);
    out_ << std::flush;
    StepOutcome outcome = StepOutcome::kDone;
    if (step == "connect") {
      outcome = connect_and_identify();
    } else if (step.rfind("sweep ", 0) == 0) {
      outcome = sweep_step(step.substr(6));
    } else if (step.rfind("impulse ", 0) == 0) {
      outcome = impulse_step(step.substr(8));
    } else if (step == "fit") {
      outcome = fit_step();
    } else if (step == "export") {
      outcome = export_step();
    } else if (step == "monitor") {
      outcome = monitor_step();
    } else {
      break;
    }
    if (outcome == StepOutcome::kSkipped) skipped_.insert(step);
    if (outcome == StepOutcome::kStop) {
      out_ << "Stopped at '" << step << "'. Progress is saved in " << options_.capture_file
           << ": run the wizard again on it to continue.\n";
      return kWizardPaused;
    }
    if (outcome == StepOutcome::kInterrupted) {
      out_ << "Stopped. Everything recorded is in " << options_.capture_file
           << ": run the wizard again on it to continue with '" << step << "'.\n";
      return kWizardInterrupted;
    }
  }
  return kWizardFinished;
}

}  // namespace

void WizardOptions::validate() const {
  if (capture_file.empty()) throw InputError("no capture file given", "CAPTURE");
  for (const auto& a : axes) {
    if (!is_axis_letter(a)) throw InputError("'" + a + "' is not an axis letter", "option --axes");
  }
  if (hits < 1 || hits > 200) throw InputError("must be 1..200", "option --hits");
  if (!(sweep_sim_speed >= 0.1 && sweep_sim_speed <= 20.0)) {
    throw InputError("must be within [0.1, 20]", "option --sweep-sim-speed");
  }
  if (!(impulse_sim_speed >= 0.1 && impulse_sim_speed <= 20.0)) {
    throw InputError("must be within [0.1, 20]", "option --impulse-sim-speed");
  }
  if (sweep_interval_us == 0 || sweep_interval_us > 100000) {
    throw InputError("must be 1..100000 us", "option --sweep-interval-us");
  }
  if (impulse_interval_us == 0 || impulse_interval_us > 100000) {
    throw InputError("must be 1..100000 us", "option --impulse-interval-us");
  }
  if (max_attempts < 1) throw InputError("must be >= 1", "max_attempts");
  gates.validate();
}

std::vector<std::string> reconcile_state(WizardState& state, const capture::Capture& capture) {
  std::vector<std::string> notes;
  std::vector<std::string> axes;
  for (const auto& axis : state.axes) {
    if (!capture.axes.count(axis)) {
      notes.push_back("axis " + axis + " has no datasheet in the capture: asked again");
      state.progress.erase(axis);
      continue;
    }
    axes.push_back(axis);
  }
  if (axes.size() != state.axes.size()) {
    state.axes = axes;
    if (state.axes.empty()) state.progress.clear();
  }
  for (auto& [axis, p] : state.progress) {
    for (auto [run, kind] : {std::pair<std::string*, const char*>{&p.sweep_run, "sweep"},
                             std::pair<std::string*, const char*>{&p.impulse_run, "impulse"}}) {
      if (!run->empty() && capture.find_run(*run) == nullptr) {
        notes.push_back("the accepted " + std::string(kind) + " run '" + *run +
                        "' is not in the capture: the " + kind + " of " + axis +
                        " is recorded again");
        run->clear();
        state.fit_accepted = state.exported = state.finished = false;
      }
      if (!run->empty()) {
        notes.push_back(std::string(kind) + " of " + axis + ": done (run '" + *run + "')");
        continue;
      }
      // The newest run of the kind for the axis, if it was not accepted.
      for (auto it = capture.runs.rbegin(); it != capture.runs.rend(); ++it) {
        if (it->axis != axis || std::string(capture::to_string(it->kind)) != kind) continue;
        notes.push_back(
            "'" + it->name + "' " +
            (it->complete && it->finished
                 ? std::string("was recorded but not accepted")
                 : "was interrupted (" +
                       (it->stop_reason.empty() ? std::string("incomplete") : it->stop_reason) +
                       ")") +
            ": the " + kind + " of " + axis + " is offered again");
        break;
      }
    }
  }
  return notes;
}

std::string shell_quote(const std::string& word) {
  const bool plain = !word.empty() && std::all_of(word.begin(), word.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '/' || c == '.' || c == '_' ||
           c == '-' || c == ':' || c == '=' || c == ',' || c == '+';
  });
  if (plain) return word;
  std::string quoted = "'";
  for (const char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::string monitor_command(const std::string& profile_file, const std::string& process_file,
                            const std::string& host, std::uint16_t port) {
  std::string command = "drivecal-monitor --profile " + shell_quote(profile_file) + " --process " +
                        shell_quote(process_file);
  if (!host.empty()) {
    command += " --host " + shell_quote(host);
    if (port != 19000) command += " --port " + std::to_string(port);
  }
  return command;
}

int run_wizard(const WizardOptions& options, Terminal& terminal) {
  std::ostream& out = terminal.out();
  const Style style{terminal.colour()};
  try {
    Wizard wizard(options, terminal);
    return wizard.run();
  } catch (const InputError& e) {
    if (acquire::stop_request().load()) {
      out << "\n"
          << style.warn("Interrupted.") << " Everything recorded is kept in "
          << options.capture_file << ": run the wizard again on it to continue.\n";
      return kWizardInterrupted;
    }
    out << "\n" << style.bad("drivecal wizard: ") << e.what() << "\n";
    return kWizardInputError;
  } catch (const TimeoutError& e) {
    out << "\n" << style.bad("drivecal wizard: ") << e.what() << "\n";
    return kWizardControlError;
  } catch (const Error& e) {
    out << "\n" << style.bad("drivecal wizard: ") << e.what() << "\n";
    return dynamic_cast<const IoError*>(&e) || dynamic_cast<const ProtocolError*>(&e)
               ? kWizardControlError
               : kWizardInputError;
  } catch (const std::exception& e) {
    out << "\n" << style.bad("drivecal wizard: unexpected error: ") << e.what() << "\n";
    return kWizardInputError;
  }
}

}  // namespace drivecal::wizard
