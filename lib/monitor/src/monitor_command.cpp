#include "drivecal/monitor/monitor_command.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <numbers>
#include <ostream>
#include <sstream>

#include "drivecal/acquire/local_virtual_tnc.hpp"
#include "drivecal/acquire/operator_link.hpp"
#include "drivecal/afc/limits_io.hpp"
#include "drivecal/core/error.hpp"
#include "drivecal/core/json_fields.hpp"
#include "drivecal/core/version.hpp"
#include "drivecal/process/process_reader.hpp"
#include "drivecal/profile/profile_io.hpp"
#include "drivecal/provenance/provenance.hpp"
#include "drivecal/runlog/standard_tables.hpp"

namespace drivecal::monitor {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The monitor process's peak resident memory (getrusage: the local virtual-tnc, a child, is not
// counted), MiB.
double peak_memory_MiB() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0.0;
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

constexpr std::uint32_t kScopeIntervalUs = 100;  // 10 kHz
constexpr double kDeg = 180.0 / std::numbers::pi;

json event_json(const MonitorEvent& e, double sim_offset_s) {
  json j = {{"type", to_string(e.kind)},
            {"source", to_string(e.source)},
            {"t_s", e.t_s},
            {"sim_t_s", e.t_s + sim_offset_s},
            {"block", e.block_number},
            {"tool", e.tool},
            {"tooth", e.tooth},
            {"value", e.value},
            {"threshold", e.threshold},
            {"x_mm", e.position_m.x() * 1e3},
            {"y_mm", e.position_m.y() * 1e3},
            {"z_mm", e.position_m.z() * 1e3}};
  if (e.kind == MonitorEventKind::kChatterStart || e.kind == MonitorEventKind::kChatterEnd) {
    j["frequency_hz"] = e.frequency_hz;
    j["start_t_s"] = e.detail_s;
  }
  if (e.source == EventSource::kLink) j["duration_s"] = e.detail_s;
  return j;
}

bool breakage_class(MonitorEventKind k) {
  return k == MonitorEventKind::kToothBreakage || k == MonitorEventKind::kTipLoss;
}

bool is_terminal(std::ostream& log) {
  return (&log == &std::cerr && ::isatty(2)) || (&log == &std::cout && ::isatty(1));
}

}  // namespace

void MonitorCommand::validate() const {
  if (profile_file.empty()) throw InputError("no profile given", "option --profile");
  if (process_file.empty()) throw InputError("no process file given", "option --process");
  if (!(realtime_factor > 0.0 && realtime_factor <= 100.0)) {
    throw InputError("must be in (0, 100]", "option --realtime-factor");
  }
  if (spindle_torque_constant_Nm_per_A && !(*spindle_torque_constant_Nm_per_A > 0.0)) {
    throw InputError("must be > 0", "option --spindle-torque-constant");
  }
  if (spindle_inertia_kgm2 && !(*spindle_inertia_kgm2 > 0.0)) {
    throw InputError("must be > 0", "option --spindle-inertia");
  }
  if (!(max_duration_s >= 0.0)) throw InputError("must be >= 0", "option --max-duration");
  if (!host.empty() && (!virtual_job_file.empty() || !virtual_machine_file.empty())) {
    throw InputError("--virtual-job and --virtual-machine are for the local virtual-tnc",
                     "option --host", "leave out --host to run a local virtual-tnc");
  }
  if (!log_file.empty() && fs::exists(log_file) && !overwrite_log) {
    throw InputError("the run log exists already", log_file,
                     "choose another --log file or give --overwrite");
  }
}

std::string remote_program_path(const process::ProcessHeader& header) {
  std::string stem = fs::path(header.program_name).stem().string();
  std::string name;
  for (char c : stem) {
    const auto u = static_cast<unsigned char>(c);
    name += std::isalnum(u) ? static_cast<char>(std::toupper(u)) : '_';
  }
  if (name.empty()) name = "MONITOR";
  return "TNC:\\nc_prog\\" + name + ".I";
}

json cutting_job_from_process(const process::ProcessHeader& h, const std::string& tools_file,
                              const json* overrides, const std::string& overrides_dir) {
  json job;
  job["format"] = "drivecal-cutting-job";
  job["format_version"] = 1;
  // Metres to millimetres, rounded to the nanometre (so 0.03 m is written 30,
  // not 30.000000000000004).
  const auto mm = [](double m) { return std::round(m * 1e9) / 1e6; };
  job["stock_mm"] = {mm(h.stock.min_m.x()), mm(h.stock.min_m.y()), mm(h.stock.min_m.z()),
                     mm(h.stock.max_m.x()), mm(h.stock.max_m.y()), mm(h.stock.max_m.z())};
  job["resolution_mm"] = mm(h.raster_resolution_m);
  job["material"] = h.material.name;
  job["coefficients"] = {{"Ktc_N_per_mm2", h.material.Ktc_N_per_m2 * 1e-6},
                         {"Krc_N_per_mm2", h.material.Krc_N_per_m2 * 1e-6},
                         {"Kac_N_per_mm2", h.material.Kac_N_per_m2 * 1e-6},
                         {"Kte_N_per_mm", h.material.Kte_N_per_m * 1e-3},
                         {"Kre_N_per_mm", h.material.Kre_N_per_m * 1e-3},
                         {"Kae_N_per_mm", h.material.Kae_N_per_m * 1e-3}};
  if (!tools_file.empty()) {
    job["tools_file"] = fs::absolute(tools_file).string();
  } else {
    json tool;
    if (!h.tool.json.empty()) {
      tool = parse_json(h.tool.json, "process header /tool json");
    } else {
      tool = {{"id", h.tool.id},
              {"type", h.tool.shape},
              {"diameter_mm", h.tool.diameter_m * 1e3},
              {"flutes", h.tool.flutes},
              {"helix_deg", h.tool.helix_angle_rad * kDeg},
              {"flute_length_mm", h.tool.flute_length_m * 1e3}};
      if (h.tool.shape == "bull-nose") tool["corner_radius_mm"] = h.tool.corner_radius_m * 1e3;
    }
    job["tools"] = {{"format", "drivecal-tools"}, {"version", 1}, {"tools", json::array({tool})}};
  }
  if (overrides != nullptr) {
    for (const auto& item : overrides->items()) {
      json value = item.value();
      const std::string& key = item.key();
      if (key.size() > 5 && key.substr(key.size() - 5) == "_file" && value.is_string()) {
        const fs::path p(value.get<std::string>());
        if (p.is_relative()) value = (fs::path(overrides_dir) / p).lexically_normal().string();
      }
      // Exactly one source each for the material and the tools: an override replaces the others.
      if (key == "materials" || key == "materials_file") job.erase("coefficients");
      if (key == "coefficients") {
        job.erase("materials");
        job.erase("materials_file");
      }
      if (key == "tools") job.erase("tools_file");
      if (key == "tools_file") job.erase("tools");
      job[key] = value;
    }
  }
  return job;
}

json summary_to_json(const SessionSummary& s, const process::ProcessData& data,
                     const json& scripted_events, double sim_offset_s) {
  json j;
  j["format"] = "drivecal-monitor-summary";
  j["format_version"] = 1;
  j["stop_reason"] = s.stop_reason;
  j["final_state"] = to_string(s.final_state);
  j["program_started"] = s.program_started;
  j["program_start_t_s"] = s.program_start_t_s;
  j["program_end_t_s"] = s.program_end_t_s;
  j["machining_time_s"] = s.machining_time_s;
  j["nominal_program_time_s"] = data.blocks.empty() ? 0.0
                                                    : data.blocks.back().t_start_nominal_s +
                                                          data.blocks.back().duration_nominal_s;
  j["wall_time_s"] = s.wall_time_s;
  j["samples"] = s.samples;
  j["sim_time_offset_s"] = sim_offset_s;
  j["estimate_delay_s"] = s.estimate_delay_s;
  j["signals"] = {{"dynamometer", s.has_dynamometer},
                  {"cutting_torque", s.has_cutting_torque},
                  {"spindle_angle", s.has_spindle_angle},
                  {"spindle_torque", s.has_spindle_torque}};

  // Scripted events: when they fired (by block: the first sample in that block; by time: the
  // simulated time), and the first detection after it.
  struct Scripted {
    std::string type;
    double fired_t_s = std::numeric_limits<double>::quiet_NaN();
    double end_t_s = std::numeric_limits<double>::infinity();
    double spindle_rad_per_s = 0.0;
  };
  const auto first_seen = [&](std::int64_t number) {
    double t = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t k = 0; k < data.blocks.size(); ++k) {
      if (data.blocks[k].block_number != number) continue;
      const double v = s.block_first_seen.size() > k ? s.block_first_seen[k] : std::nan("");
      if (!std::isnan(v) && (std::isnan(t) || v < t)) t = v;
    }
    return t;
  };
  const auto spindle_at = [&](std::int64_t number) {
    for (const auto& b : data.blocks) {
      if (b.block_number == number) return b.spindle_speed_rad_per_s;
    }
    return data.blocks.empty() ? 0.0 : data.blocks.back().spindle_speed_rad_per_s;
  };
  std::vector<Scripted> scripted;
  json scripted_out = json::array();
  if (scripted_events.is_array()) {
    for (const json& e : scripted_events) {
      Scripted x;
      x.type = e.value("type", "");
      std::int64_t block = e.contains("block") ? e["block"].get<std::int64_t>() : -1;
      if (block >= 0) {
        x.fired_t_s = first_seen(block);
        x.spindle_rad_per_s = spindle_at(block);
      } else if (e.contains("t_s")) {
        x.fired_t_s = e["t_s"].get<double>() - sim_offset_s;
        for (const auto& b : data.blocks) {
          x.spindle_rad_per_s = std::max(x.spindle_rad_per_s, b.spindle_speed_rad_per_s);
        }
      } else {
        x.fired_t_s = s.program_start_t_s;
      }
      if (e.contains("end_block")) x.end_t_s = first_seen(e["end_block"].get<std::int64_t>());
      if (e.contains("end_t_s")) x.end_t_s = e["end_t_s"].get<double>() - sim_offset_s;
      if (std::isnan(x.end_t_s)) x.end_t_s = std::numeric_limits<double>::infinity();
      scripted.push_back(x);
    }
  }
  // Detections.
  json detections = json::array(), baseline = json::array(), control = json::array(),
       link = json::array();
  int false_virtual = 0, false_baseline = 0, false_chatter = 0, overloads = 0;
  std::vector<double> first_virtual(scripted.size(), std::nan("")),
      first_baseline(scripted.size(), std::nan(""));
  for (const MonitorEvent& e : s.events) {
    json je = event_json(e, sim_offset_s);
    if (e.source == EventSource::kController) {
      control.push_back(je);
      continue;
    }
    if (e.source == EventSource::kLink) {
      link.push_back(je);
      continue;
    }
    // The latest scripted event of the matching class fired before the detection explains it.
    int explained = -1;
    for (std::size_t k = 0; k < scripted.size(); ++k) {
      const Scripted& x = scripted[k];
      if (std::isnan(x.fired_t_s) || e.t_s < x.fired_t_s) continue;
      const bool breakage = x.type == "tooth_breakage" || x.type == "tip_loss";
      if (breakage_class(e.kind) && breakage) explained = static_cast<int>(k);
      if (e.kind == MonitorEventKind::kChatterStart && x.type == "chatter" &&
          e.t_s <= x.end_t_s + 1.0) {
        explained = static_cast<int>(k);
      }
    }
    je["explained_by"] = explained >= 0 ? json(explained) : json(nullptr);
    if (explained >= 0) {
      auto& first = e.source == EventSource::kBaseline ? first_baseline : first_virtual;
      double& f = first[static_cast<std::size_t>(explained)];
      if (std::isnan(f)) f = e.t_s;
    } else if (breakage_class(e.kind)) {
      (e.source == EventSource::kBaseline ? false_baseline : false_virtual)++;
    } else if (e.kind == MonitorEventKind::kChatterStart) {
      ++false_chatter;
    }
    if (e.kind == MonitorEventKind::kOverload) ++overloads;
    (e.source == EventSource::kBaseline ? baseline : detections).push_back(je);
  }
  for (std::size_t k = 0; k < scripted.size(); ++k) {
    json x = scripted_events[k];
    const Scripted& sc = scripted[k];
    x["fired_t_s"] = std::isnan(sc.fired_t_s) ? json(nullptr) : json(sc.fired_t_s);
    const auto delay = [&](double t) -> json {
      if (std::isnan(t) || std::isnan(sc.fired_t_s)) return nullptr;
      return t - sc.fired_t_s;
    };
    x["detected"] = !std::isnan(first_virtual[k]);
    x["detection_delay_s"] = delay(first_virtual[k]);
    x["baseline_detected"] = !std::isnan(first_baseline[k]);
    x["baseline_delay_s"] = delay(first_baseline[k]);
    if (!std::isnan(first_virtual[k]) && sc.spindle_rad_per_s > 0.0 && !std::isnan(sc.fired_t_s)) {
      x["detection_delay_revolutions"] =
          (first_virtual[k] - sc.fired_t_s) * sc.spindle_rad_per_s / (2.0 * std::numbers::pi);
    }
    scripted_out.push_back(x);
  }
  j["detections"] = detections;
  j["baseline_detections"] = baseline;
  j["control_events"] = control;
  j["link_events"] = link;
  j["scripted_events"] = scripted_out;
  j["false_alarms"] = {{"virtual", false_virtual},
                       {"baseline", false_baseline},
                       {"chatter", false_chatter},
                       {"overload_detections", overloads}};
  // Per tool: the measured/virtual load ratio trend against its wear limit (docs/detection.md,
  // "Wear tracker"); the time to the limit is null when the ratio is not rising.
  json wear = json::array();
  for (const detect::ToolWearState& w : s.wear) {
    const double to_limit_s = w.time_to_limit_s();
    wear.push_back({{"tool", w.tool},
                    {"cut_time_s", w.cut_time_s},
                    {"ratio", w.ratio_ewma},
                    {"tracked", w.tracked()},
                    {"limit_ratio", w.limit_ratio},
                    {"slope_per_min", 60.0 * w.slope_per_s},
                    {"limit_reached", w.limit_reached},
                    {"time_to_limit_s", to_limit_s >= 0.0 ? json(to_limit_s) : json(nullptr)}});
  }
  j["wear"] = std::move(wear);
  const OverrideStats& o = s.overrides;
  json modes;
  for (int m = 0; m < 7; ++m) {
    modes[std::string(afc::to_string(static_cast<afc::ControlMode>(m)))] = o.mode_steps[m];
  }
  j["overrides"] = {{"steps", o.steps},
                    {"writes", o.writes},
                    {"writes_skipped", o.writes_skipped},
                    {"min_written", o.min_written},
                    {"max_written", o.max_written},
                    {"mean_written", o.mean_written},
                    {"material_steps", o.material_steps},
                    {"min_in_material", o.min_in_material},
                    {"max_in_material", o.max_in_material},
                    {"mean_in_material", o.mean_in_material},
                    {"operator_yield_steps", o.operator_yield_steps},
                    {"mode_steps", modes}};
  j["link"] = {{"scope_losses", s.link.scope_losses},
               {"override_losses", s.link.override_losses},
               {"reconnects", s.link.reconnects},
               {"longest_outage_s", s.link.longest_outage_s},
               {"longest_report_delay_s", s.link.longest_report_delay_s},
               {"lost_samples", s.link.lost_samples},
               {"ring_dropped", s.link.ring_dropped}};
  j["timing"] = {{"per_sample_cpu_us", s.timing.per_sample_cpu_us},
                 {"per_sample_wall_us", s.timing.per_sample_wall_us},
                 {"block_latency_p50_ms", s.timing.block_latency_p50_ms},
                 {"block_latency_max_ms", s.timing.block_latency_max_ms},
                 {"decision_latency_p50_ms", s.timing.decision_latency_p50_ms},
                 {"decision_latency_max_ms", s.timing.decision_latency_max_ms},
                 {"blocks", s.timing.blocks},
                 {"peak_memory_MiB", peak_memory_MiB()}};
  const ProcessorStats& p = s.processor;
  j["tracking"] = {
      {"located_fraction", p.samples > 0 ? static_cast<double>(p.located) / p.samples : 0.0},
      {"off_path_samples", p.off_path},
      {"unknown_block_samples", p.unknown_block},
      {"invalid_samples", p.invalid_samples},
      {"gaps", p.gaps},
      {"breakage_windows", p.breakage_windows},
      {"breakage_judged", p.breakage_judged}};
  json skips = json::object();
  for (int i = 0; i < detect::kSkipReasonCount; ++i) {
    const auto reason = static_cast<detect::SkipReason>(i);
    if (reason == detect::SkipReason::kNone) continue;
    skips[detect::to_string(reason)] = p.breakage_skips[static_cast<std::size_t>(i)];
  }
  j["tracking"]["breakage_skipped"] = std::move(skips);
  if (s.has_dynamometer && s.validation.samples > 0) {
    const ValidationStats& v = s.validation;
    j["validation"] = {
        {"samples", v.samples},
        {"feed_peak_N", v.feed_peak_N},
        {"feed_rms_error_N", v.feed_rms_error_N},
        {"feed_nrms", v.feed_nrms},
        {"feed_rms_error_uncompensated_N", v.feed_rms_error_uncompensated_N},
        {"feed_nrms_uncompensated", v.feed_nrms_uncompensated},
        {"band_limit_hz", v.band_limit_hz},
        {"feed_peak_band_limited_N", v.feed_peak_band_limited_N},
        {"feed_rms_error_band_limited_N", v.feed_rms_error_band_limited_N},
        {"feed_nrms_band_limited", v.feed_nrms_band_limited},
        {"feed_rms_error_uncompensated_band_limited_N",
         v.feed_rms_error_uncompensated_band_limited_N},
        {"feed_nrms_uncompensated_band_limited", v.feed_nrms_uncompensated_band_limited},
        {"torque_samples", v.torque_samples},
        {"torque_peak_Nm", v.torque_peak_Nm},
        {"torque_rms_error_Nm", v.torque_rms_error_Nm},
        {"torque_nrms", v.torque_nrms}};
  } else {
    j["validation"] = nullptr;
  }
  j["blocks"] = s.blocks.size();
  return j;
}

int run_monitor(const MonitorCommand& c, std::ostream& log) {
  const bool terminal = is_terminal(log);
  bool status_shown = false;
  const auto line = [&](const std::string& text) {
    if (status_shown) log << "\r\033[K";
    status_shown = false;
    log << text << "\n" << std::flush;
  };
  // ---- inputs (exit 1 on any error) ----
  profile::Profile profile;
  process::ProcessData data;
  afc::LimitsTable limits;
  SessionOptions options;
  try {
    c.validate();
    profile = profile::read_profile_file(c.profile_file);
    check_profile_fits_scope(profile, kScopeIntervalUs, c.profile_file);
    data = process::read_process(c.process_file);
    if (!c.limits_file.empty()) limits = afc::read_limits_file(c.limits_file);
    limits.validate(c.limits_file.empty() ? "default limits" : c.limits_file);
    options.limits = limits;
    auto& po = options.processor;
    po.sample_rate_hz = 1e6 / kScopeIntervalUs;
    std::optional<estimation::SpindleParameters> spindle;
    if (profile.spindle) {
      spindle =
          estimation::SpindleParameters{profile.spindle->torque_constant_Nm_per_A,
                                        profile.spindle->inertia_kgm2, profile.spindle->friction};
    }
    if (c.spindle_torque_constant_Nm_per_A) {
      if (!spindle) spindle = estimation::SpindleParameters{};
      spindle->torque_constant_Nm_per_A = *c.spindle_torque_constant_Nm_per_A;
    }
    if (c.spindle_inertia_kgm2) {
      if (!spindle) {
        throw InputError("a spindle inertia without a torque constant", "option --spindle-inertia",
                         "give --spindle-torque-constant too (or a profile spindle section)");
      }
      spindle->inertia_kgm2 = *c.spindle_inertia_kgm2;
    }
    if (spindle) spindle->validate("spindle");
    po.spindle = spindle;
    if (spindle) {
      po.wear.use_resultant = false;  // the torque ratio is unbiased (sample_processor.hpp)
      // Breakage and tip loss on the torque alone: per tooth period the sensorless |F_xy| scatters
      // by ±30–100 N (residual σ ≈ 0.2–0.4 at 150–300 N), the torque by ≈ ±0.05–0.1 N·m
      // (σ ≈ 0.03); inverse-variance weights would give the force channel ~1 % (docs/monitor.md,
      // "afc_steps.nc false alarms").
      po.breakage.use_resultant = false;
    }
    po.chatter_enabled = c.chatter_enabled;
    po.wear.default_limit_ratio = limits.defaults.wear_limit_ratio;
    for (const auto& t : limits.tools) po.wear.limits.push_back({t.tool, t.wear_limit_ratio});
    options.controller.period_s = po.control_period_s;
    options.controller.strategy = c.feedback_only ? afc::ControlStrategy::kFeedbackOnly
                                                  : afc::ControlStrategy::kFeedforwardFeedback;
    options.control_enabled = c.control_enabled;
    options.max_duration_s = c.max_duration_s;
    options.stop_request = c.stop_request;
    options.validate();
  } catch (const Error& e) {
    line(std::string("drivecal-monitor: ") + e.what());
    return kExitInputError;
  }
  line("Profile " + c.profile_file + ": " + std::to_string(profile.axes.size()) + " axes at " +
       std::to_string(static_cast<int>(profile.sample_rate_hz)) + " Hz");
  line("Process " + c.process_file + ": program " + data.header.program_name + ", tool T" +
       std::to_string(data.header.tool.id) + " (" + std::to_string(data.header.tool.flutes) +
       " flutes), " + std::to_string(data.states.size()) + " states");
  if (!options.processor.spindle) {
    line(
        "No spindle parameters (profile has no spindle section, no --spindle-torque-constant): "
        "no spindle torque, the detectors use the tool-tip forces only");
  }

  // ---- the control ----
  std::unique_ptr<acquire::LocalVirtualTnc> local;
  std::unique_ptr<acquire::OperatorLink> simulated_operator;
  json scripted = json::array();
  std::string job_path;
  Lsv2LinkOptions link;
  link.host = c.host;
  link.port = c.port;
  link.interval_us = kScopeIntervalUs;
  const std::string program_path = remote_program_path(data.header);
  try {
    if (c.host.empty()) {
      json overrides;
      std::string overrides_dir = ".";
      if (!c.virtual_job_file.empty()) {
        overrides = read_json_file(c.virtual_job_file);
        overrides_dir = fs::absolute(c.virtual_job_file).parent_path().string();
        if (overrides.contains("events")) scripted = overrides["events"];
      }
      const json job = cutting_job_from_process(data.header, c.tools_file,
                                                c.virtual_job_file.empty() ? nullptr : &overrides,
                                                overrides_dir);
      job_path = (fs::temp_directory_path() /
                  ("drivecal-monitor-job-" + std::to_string(::getpid()) + ".json"))
                     .string();
      {
        std::ofstream out(job_path);
        out << job.dump(2) << "\n";
        if (!out) throw IoError("cannot write the cutting job", job_path);
      }
      acquire::LocalVirtualTncOptions vo;
      vo.machine_file = c.virtual_machine_file;
      vo.extra_arguments = {"--job", job_path};
      if (c.realtime_factor != 1.0) {
        vo.extra_arguments.push_back("--realtime-factor");
        vo.extra_arguments.push_back(std::to_string(c.realtime_factor));
      }
      line(
          "No --host given: starting a local virtual-tnc (simulated machining centre) with the "
          "process file's program, tool, material and stock" +
          std::string(
              scripted.empty() ? "" : ", " + std::to_string(scripted.size()) + " scripted events"));
      local = std::make_unique<acquire::LocalVirtualTnc>(vo);
      link.host = local->host();
      link.port = static_cast<std::uint16_t>(local->lsv2_port());
      line("virtual-tnc on " + link.host + ":" + std::to_string(link.port) +
           " (log: " + local->log_file() + ")");
      simulated_operator =
          std::make_unique<acquire::OperatorLink>(link.host, local->operator_port());
      lsv2client::Client files;
      files.connect(link.host, link.port);
      lsv2client::UploadOptions upload;
      upload.overwrite = true;
      files.upload(data.header.program_text, program_path, upload);
      files.disconnect();
      simulated_operator->command("select " + program_path);
      line("Uploaded and selected " + program_path);
    }
  } catch (const InputError& e) {
    line(std::string("drivecal-monitor: ") + e.what());
    return kExitInputError;
  } catch (const Error& e) {
    line(std::string("drivecal-monitor: ") + e.what());
    return kExitRuntimeError;
  }

  // ---- run log ----
  std::unique_ptr<runlog::RunLogWriter> writer;
  try {
    if (!c.log_file.empty()) {
      runlog::RunHeader header;
      header.tool_version = std::string("drivecal-monitor ") + kVersion;
      header.machine = c.host.empty() ? "local virtual-tnc" : c.host + ":" + std::to_string(c.port);
      header.profile_path = c.profile_file;
      header.profile_sha256 = provenance::sha256_file(c.profile_file);
      header.process_path = c.process_file;
      header.process_sha256 = provenance::sha256_file(c.process_file);
      if (!c.limits_file.empty()) header.attributes.push_back({"limits_path", c.limits_file});
      std::vector<runlog::TableSpec> tables = {runlog::signals_table(1000.0),
                                               runlog::control_table(10.0), runlog::events_table(),
                                               runlog::blocks_table()};
      for (const auto& column : SampleProcessor::extra_signal_columns()) {
        tables[0].columns.push_back(column);
      }
      runlog::WriterOptions wo;
      wo.overwrite = c.overwrite_log;
      writer = std::make_unique<runlog::RunLogWriter>(c.log_file, header, tables, wo);
    }
  } catch (const InputError& e) {
    line(std::string("drivecal-monitor: ") + e.what());
    return kExitInputError;
  } catch (const Error& e) {
    line(std::string("drivecal-monitor: ") + e.what());
    return kExitRuntimeError;
  }

  // ---- the session ----
  Lsv2ScopeSource scope(link);
  Lsv2ControlLink control(link, simulated_operator.get());
  SessionSummary summary;
  double sim_offset_s = 0.0;
  try {
    MonitorSession session(profile, data, options, scope, control, writer.get(), c.profile_file);
    line("Estimate delay τ_c " + std::to_string(session.processor().estimate_delay_s() * 1e3) +
         " ms; " +
         (c.control_enabled ? "adaptive feed control on" : "monitoring only (--no-control)"));
    session.on_message(line);
    if (!c.quiet) {
      auto last_plain = std::make_shared<double>(-1e9);
      session.on_status([&, last_plain](const StatusLine& s) {
        if (terminal) {
          log << "\r\033[K" << s.text() << std::flush;
          status_shown = true;
        } else if (s.t_s - *last_plain >= 5.0) {
          *last_plain = s.t_s;
          log << s.text() << "\n" << std::flush;
        }
      });
    }
    session.on_ready([&] {
      if (simulated_operator) {
        const std::string status = simulated_operator->command("status");
        const auto at = status.find("t_s=");
        if (at != std::string::npos) {
          sim_offset_s = std::stod(status.substr(at + 4)) - session.latest_scope_t_s();
        }
        simulated_operator->command("start");
        line("The simulated operator pressed cycle start");
      } else {
        line("At the machine: select " + program_path +
             " (the process file's program) and press NC start. Monitoring is running.");
      }
    });
    summary = session.run();
  } catch (const InputError& e) {
    line(std::string("drivecal-monitor: ") + e.what());
    return kExitInputError;
  } catch (const Error& e) {
    line(std::string("drivecal-monitor: ") + e.what());
    if (writer) {
      try {
        writer->close({false, std::string("failed: ") + e.what(), {}});
      } catch (const Error&) {
      }
    }
    return kExitRuntimeError;
  }
  if (status_shown) line("");
  int code = kExitFinished;
  if (summary.stop_reason == "interrupted by the user") {
    code = kExitInterrupted;
  } else if (summary.final_state != ProgramState::kFinished) {
    code = kExitNotFinished;
  }

  // ---- outputs ----
  const json summary_json = [&] {
    json j = summary_to_json(summary, data, scripted, sim_offset_s);
    j["exit_code"] = code;
    j["profile"] = c.profile_file;
    j["process"] = c.process_file;
    j["log"] = c.log_file;
    j["local_control"] = c.host.empty();
    return j;
  }();
  try {
    if (writer) {
      runlog::RunEnd end;
      end.complete = code == kExitFinished;
      end.stop_reason = summary.stop_reason.empty() ? "unknown" : summary.stop_reason;
      writer->close(end);
    }
    if (!c.csv_file.empty()) runlog::write_block_summary_csv(c.csv_file, summary.blocks);
    if (!c.summary_file.empty()) {
      std::ofstream out(c.summary_file);
      out << summary_json.dump(2) << "\n";
      if (!out) throw IoError("cannot write the summary", c.summary_file);
    }
  } catch (const Error& e) {
    line(std::string("drivecal-monitor: ") + e.what());
    return kExitRuntimeError;
  }
  if (!job_path.empty()) {
    std::error_code ignored;
    fs::remove(job_path, ignored);
  }
  // ---- the summary for the operator ----
  std::ostringstream out;
  out << std::fixed << std::setprecision(2);
  out << "Run: " << summary.stop_reason << "; machining time " << summary.machining_time_s
      << " s (nominal " << summary_json["nominal_program_time_s"].get<double>() << " s at 100 %)\n";
  out << "Detections (virtual model): " << summary_json["detections"].size()
      << ", baseline detector: " << summary_json["baseline_detections"].size()
      << "; false alarms virtual " << summary_json["false_alarms"]["virtual"].get<int>()
      << ", baseline " << summary_json["false_alarms"]["baseline"].get<int>() << "\n";
  const json& fired = summary_json["scripted_events"];
  for (std::size_t i = 0; i < fired.size(); ++i) {
    const json& e = fired[i];
    out << "  scripted " << e.value("type", "?") << ": "
        << (e["detected"].get<bool>() ? "detected" : "NOT detected");
    if (e.contains("detection_delay_revolutions")) {
      out << " after " << e["detection_delay_s"].get<double>() * 1e3 << " ms ("
          << e["detection_delay_revolutions"].get<double>() << " rev)";
    }
    // The block of the first detection this event explains.
    for (const json& d : summary_json["detections"]) {
      const json& by = d["explained_by"];
      if (by.is_number_integer() && by.get<std::size_t>() == i && d.contains("block")) {
        out << " in block N" << d["block"].get<std::int64_t>();
        break;
      }
    }
    out << "\n";
  }
  for (const json& w : summary_json["wear"]) {
    out << "Wear T" << w["tool"].get<int>() << ": load ratio " << w["ratio"].get<double>()
        << " (limit " << w["limit_ratio"].get<double>() << ", " << std::showpos
        << w["slope_per_min"].get<double>() * 100 << std::noshowpos << " %/min over "
        << w["cut_time_s"].get<double>() << " s of steady cutting)"
        << (w["limit_reached"].get<bool>() ? ", WEAR LIMIT REACHED" : "") << "\n";
  }
  out << "Override written: min " << summary.overrides.min_written * 100 << " %, max "
      << summary.overrides.max_written * 100 << " %, mean in material "
      << summary.overrides.mean_in_material * 100 << " %\n";
  if (!summary_json["validation"].is_null()) {
    out << "Feed force vs dynamometer: NRMS " << summary.validation.feed_nrms * 100
        << " % of the peak " << summary.validation.feed_peak_N << " N (uncompensated "
        << summary.validation.feed_nrms_uncompensated * 100 << " %)";
    if (summary.validation.band_limit_hz > 0.0) {
      out << "; below " << summary.validation.band_limit_hz
          << " Hz: " << summary.validation.feed_nrms_band_limited * 100 << " % (uncompensated "
          << summary.validation.feed_nrms_uncompensated_band_limited * 100 << " %)";
    }
    out << "\n";
  }
  out << "Per sample " << summary.timing.per_sample_wall_us << " µs processing ("
      << summary.timing.per_sample_cpu_us << " µs CPU with polling); block latency p50 "
      << summary.timing.block_latency_p50_ms << " ms; link losses " << summary.link.scope_losses
      << " scope, " << summary.link.override_losses << " override; peak memory "
      << summary_json["timing"]["peak_memory_MiB"].get<double>() << " MiB\n";
  log << out.str() << std::flush;
  return code;
}

}  // namespace drivecal::monitor
