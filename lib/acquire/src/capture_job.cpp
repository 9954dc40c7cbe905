#include "drivecal/acquire/capture_job.hpp"

#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <thread>

#include "drivecal/acquire/datasheet.hpp"
#include "drivecal/acquire/impulse_plan.hpp"
#include "drivecal/acquire/local_virtual_tnc.hpp"
#include "drivecal/acquire/operator_link.hpp"
#include "drivecal/acquire/progress.hpp"
#include "drivecal/acquire/scope_layout.hpp"
#include "drivecal/acquire/sweep_plan.hpp"
#include "drivecal/acquire/traverse_monitor.hpp"
#include "drivecal/capture/capture_writer.hpp"
#include "drivecal/capture/format.hpp"
#include "drivecal/capture/run_writer.hpp"
#include "drivecal/core/error.hpp"
#include "drivecal/core/json_fields.hpp"
#include "drivecal/lsv2client/client.hpp"
#include "summary_analysis.hpp"

namespace drivecal::acquire {
namespace fs = std::filesystem;

namespace {

extern "C" void on_stop_signal(int) { stop_request().store(true); }

// Hammer force above which the live counter sees a hit (the summary and the identification
// find hits themselves, from the whole record).
constexpr double kLiveHitThreshold_N = 20.0;
constexpr double kLiveHitRefractory_s = 0.2;
// Traverse: the delay from asking the simulated operator for a hit to seeing it is taken as this
// factor times the longest one measured (at least kInitialHitDelay_s); a hit that has not shown
// this long after that delay is asked for again.
constexpr double kHitDelayMargin = 1.25;
constexpr double kHitRequestTimeout_s = 3.0;

// Nominal time from program start until `hits` hits are in on the traverse at the job's rhythm
// (each pass holds hits from the settled plateau on while the window still fits before its end).
double expected_traverse_s(const ImpulsePlan& plan, const CaptureJob& job) {
  const double per_hit_s = kImpulsePlateauSettle_s + kInitialHitDelay_s + job.impulse_window_s;
  const double spacing_s = job.hit_interval_s + 0.5;
  int left = job.hits;
  for (const TraversePass& pass : plan.program.passes) {
    if (pass.constant_s < per_hit_s) continue;
    const int fits = 1 + static_cast<int>(std::floor((pass.constant_s - per_hit_s) / spacing_s));
    if (fits >= left) {
      return pass.start_s + kImpulsePlateauSettle_s + kInitialHitDelay_s + (left - 1) * spacing_s;
    }
    left -= fits;
  }
  return plan.nominal_duration_s;
}

std::string next_run_name(const capture::CaptureWriter& writer, capture::RunKind kind,
                          const std::string& axis) {
  for (int n = 1;; ++n) {
    const std::string name =
        std::string(capture::to_string(kind)) + "_" + axis + "_" + std::to_string(n);
    if (!writer.has_run(name)) return name;
  }
}

// The plateaus of a sweep as they are recorded, for CaptureObserver::on_plateau: per planned
// plateau the samples in its blocks whose speed (running mean over kLiveSmoothing_s) is within
// kLivePlateauBand of the planned one, reported when the block number passes the plateau.
// summarise_sweep judges the whole record afterwards with a centred mean.
class LivePlateaus {
 public:
  LivePlateaus(const SweepProgram& program, double sample_rate_hz)
      : window_(
            std::max<std::size_t>(1, static_cast<std::size_t>(kLiveSmoothing_s * sample_rate_hz))) {
    for (const auto& segment : program.segments) {
      if (segment.kind == SweepSegmentKind::kPlateau) plateaus_.push_back(segment);
    }
  }
  std::size_t count() const { return plateaus_.size(); }

  void add(double block_number, double velocity, double current, const CaptureObserver& observer) {
    recent_sum_ += velocity;
    recent_.push_back(velocity);
    if (recent_.size() > window_) {
      recent_sum_ -= recent_[recent_.size() - window_ - 1];
    }
    if (recent_.size() > 4 * window_) recent_.erase(recent_.begin(), recent_.end() - window_);
    const double smoothed = recent_sum_ / static_cast<double>(std::min(recent_.size(), window_));
    while (next_ < plateaus_.size() &&
           block_number > static_cast<double>(plateaus_[next_].last_block_number)) {
      emit(observer);
    }
    if (next_ >= plateaus_.size()) return;
    const SweepSegment& segment = plateaus_[next_];
    if (block_number < static_cast<double>(segment.first_block_number)) return;
    const double nominal = segment.direction * segment.motor_speed_rad_per_s;
    const double band =
        std::max(kLivePlateauBandFloor_rad_per_s, kLivePlateauBand * segment.motor_speed_rad_per_s);
    if (std::abs(smoothed - nominal) > band) return;
    sum_v_ += velocity;
    sum_i_ += current;
    sum_i2_ += current * current;
    ++samples_;
  }
  // The plateaus not yet reported when recording ends (the run stopped inside them).
  void finish(const CaptureObserver& observer) {
    if (next_ < plateaus_.size() && samples_ > 0) emit(observer);
  }

 private:
  static constexpr double kLiveSmoothing_s = 0.02;
  static constexpr double kLivePlateauBand = 0.03;
  static constexpr double kLivePlateauBandFloor_rad_per_s = 0.01;

  void emit(const CaptureObserver& observer) {
    const SweepSegment& segment = plateaus_[next_];
    PlateauSummary p;
    p.direction = segment.direction;
    p.nominal_velocity_rad_per_s = segment.direction * segment.motor_speed_rad_per_s;
    p.samples = samples_;
    if (samples_ > 0) {
      const double n = static_cast<double>(samples_);
      p.mean_velocity_rad_per_s = sum_v_ / n;
      p.mean_current_A = sum_i_ / n;
      p.std_current_A = std::sqrt(std::max(0.0, sum_i2_ / n - p.mean_current_A * p.mean_current_A));
    }
    if (observer.on_plateau) observer.on_plateau(p, next_, plateaus_.size());
    ++next_;
    sum_v_ = sum_i_ = sum_i2_ = 0.0;
    samples_ = 0;
  }

  std::vector<SweepSegment> plateaus_;
  std::size_t window_;
  std::vector<double> recent_;
  double recent_sum_ = 0.0;
  std::size_t next_ = 0;
  double sum_v_ = 0.0, sum_i_ = 0.0, sum_i2_ = 0.0;
  std::size_t samples_ = 0;
};

std::string control_text(const lsv2client::Client& client) {
  const auto& v = client.versions();
  return v.control + " (NC " + v.nc_software + ")";
}

}  // namespace

std::atomic<bool>& stop_request() noexcept {
  static std::atomic<bool> flag{false};
  return flag;
}

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

void CaptureJob::validate() const {
  if (axis.size() != 1 || axis[0] < 'A' || axis[0] > 'Z') {
    throw InputError("axis must be one capital letter, not '" + axis + "'", "option --axis");
  }
  if (kind == capture::RunKind::kCut) {
    throw InputError("cut runs are recorded by drivecal-monitor", "capture kind");
  }
  if (output_file.empty()) throw InputError("no output file given", "option -o");
  if (!run_name.empty() && !capture::is_valid_object_name(run_name)) {
    throw InputError("run name '" + run_name + "' is not 1-64 characters of [A-Za-z0-9_.-]",
                     "option --run");
  }
  if (interval_us == 0 || interval_us > 100000) {
    throw InputError("scope interval must be 1..100000 us", "option --interval-us");
  }
  if (!(flush_interval_s >= 0.01 && flush_interval_s <= 60)) {
    throw InputError("flush interval must be within [0.01, 60] s", "option --flush-s");
  }
  if (speeds < 2 || speeds > 40) throw InputError("must be 2..40", "option --speeds");
  if (!(plateau_s >= 0.1 && plateau_s <= 60)) {
    throw InputError("must be within [0.1, 60] s", "option --plateau-s");
  }
  if (hits < 1 || hits > 200) throw InputError("must be 1..200", "option --hits");
  if (!(hit_interval_s >= 0.5 && hit_interval_s <= 60)) {
    throw InputError("must be within [0.5, 60] s", "option --hit-interval-s");
  }
  if (!(impulse_tail_s >= 0.2 && impulse_tail_s <= 60)) {
    throw InputError("must be within [0.2, 60] s", "option --tail-s");
  }
  if (!(max_duration_s >= 0)) throw InputError("must be >= 0", "option --max-duration-s");
  if (!(traverse_feed_mm_per_min == 0.0 ||
        (traverse_feed_mm_per_min >= 10.0 && traverse_feed_mm_per_min <= 100000.0))) {
    throw InputError("must be 0 (hits at standstill) or within [10, 100000] mm/min",
                     "option --traverse-feed");
  }
  if (!(impulse_window_s >= 0.2 && impulse_window_s <= 10.0)) {
    throw InputError("must be within [0.2, 10] s", "option --impulse-window-s");
  }
}

CaptureSummary run_capture(const ControlTarget& target, const CaptureJob& job, std::ostream& log,
                           const CaptureObserver* observer) {
  job.validate();
  const bool sweep = job.kind == capture::RunKind::kSweep;
  // Impulse on a moving axis (docs/frf.md, "Hits on a moving axis").
  const bool traverse = !sweep && job.traverse_feed_mm_per_min > 0.0;

  // ---- the control ---------------------------------------------------------------------------
  std::unique_ptr<LocalVirtualTnc> local;
  std::unique_ptr<OperatorLink> simulated_operator;
  std::string host = target.host;
  std::uint16_t port = target.port;
  if (host.empty()) {
    log << "No --host given: starting a local virtual-tnc (simulated machining centre)";
    LocalVirtualTncOptions options;
    options.machine_file = target.local_machine_file;
    options.extra_arguments = target.local_arguments;
    local = std::make_unique<LocalVirtualTnc>(options);
    host = local->host();
    port = static_cast<std::uint16_t>(local->lsv2_port());
    log << " on " << host << ":" << port << " (log: " << local->log_file() << ")\n";
    simulated_operator = std::make_unique<OperatorLink>(host, local->operator_port());
  }
  lsv2client::ClientOptions client_options;
  client_options.timeout_s = target.timeout_s;
  lsv2client::Client control(client_options);
  control.connect(host, port);
  CaptureSummary summary;
  summary.control = control_text(control);
  summary.local_control = static_cast<bool>(local);
  log << "Connected to " << summary.control << " at " << host << ":" << port << "\n";

  // ---- datasheet and capture file ------------------------------------------------------------
  summary.datasheet = resolve_datasheet(
      job.datasheet, job.axis, [&](const std::string& name) -> std::optional<std::string> {
        try {
          return control.read_machine_parameter(name);
        } catch (const lsv2client::Lsv2Error&) {
          return std::nullopt;  // the control has no such parameter
        }
      });
  log << "Axis " << job.axis << ": K_t " << summary.datasheet.torque_constant_Nm_per_A
      << " N·m/A, lead " << summary.datasheet.screw_lead_mm << " mm, efficiency "
      << summary.datasheet.efficiency << "\n";

  capture::WriterOptions writer_options;
  writer_options.flush_interval_s = job.flush_interval_s;
  auto writer =
      fs::exists(job.output_file)
          ? capture::CaptureWriter::open(job.output_file, writer_options)
          : capture::CaptureWriter::create(job.output_file, summary.control,
                                           {{job.axis, summary.datasheet}}, writer_options);
  for (const auto& note : writer.recovery_notes())
    log << "Recovered " << job.output_file << ": " << note << "\n";
  writer.set_axis(job.axis, summary.datasheet);
  summary.file = job.output_file;
  summary.run = job.run_name.empty() ? next_run_name(writer, job.kind, job.axis) : job.run_name;
  if (writer.has_run(summary.run)) {
    throw InputError("the capture already has a run '" + summary.run + "'", job.output_file,
                     "choose another --run name; recorded runs are never overwritten");
  }

  // ---- sweep program -------------------------------------------------------------------------
  std::optional<SweepPlan> plan;
  if (sweep) {
    plan = plan_sweep(job, summary.datasheet, control);
    log << "Sweep program " << plan->remote_path << ": " << plan->plateau_count
        << " plateaus, nominal " << format_duration(plan->nominal_duration_s) << "\n";
    lsv2client::UploadOptions upload;
    upload.overwrite = true;
    control.upload(plan->program_text, plan->remote_path, upload);
  }
  std::optional<ImpulsePlan> impulse_plan;
  if (traverse) {
    impulse_plan = plan_impulse(job, summary.datasheet, control);
    const TraverseProgram& p = impulse_plan->program;
    char line[256];
    std::snprintf(line, sizeof line,
                  "Traverse program %s: %zu passes between %.1f and %.1f mm at F%.0f "
                  "(%.2f rad/s), %.1f s at constant feed per pass, nominal ",
                  impulse_plan->remote_path.c_str(), p.passes.size(), p.low_mm, p.high_mm,
                  p.feed_mm_per_min, p.motor_speed_rad_per_s, p.full_pass_constant_s);
    log << line << format_duration(impulse_plan->nominal_duration_s) << "\n";
    lsv2client::UploadOptions upload;
    upload.overwrite = true;
    control.upload(impulse_plan->program_text, impulse_plan->remote_path, upload);
  }
  const std::string program_path =
      sweep ? plan->remote_path : (traverse ? impulse_plan->remote_path : std::string());
  summary.traverse_feed_mm_per_min = traverse ? impulse_plan->program.feed_mm_per_min : 0.0;

  // ---- scope ---------------------------------------------------------------------------------
  ScopeLayout layout = job.scope_map_file.empty()
                           ? default_scope_layout(job.kind, job.axis)
                           : scope_layout_from_json(read_json_file(job.scope_map_file),
                                                    job.scope_map_file, job.axis);
  layout.validate(job.scope_map_file.empty() ? "default scope layout" : job.scope_map_file);
  lsv2client::Client scope(client_options);
  scope.connect(host, port);
  const auto channels = scope.scope_channels();
  const auto resolved = resolve_scope_layout(layout, channels);
  std::vector<lsv2::ScopeSignal> signals;
  for (const auto& r : resolved) signals.push_back(r.signal);
  auto stream = scope.open_scope(signals, job.interval_us);
  std::vector<double> factors;
  capture::RunSpec spec;
  spec.kind = job.kind;
  spec.axis = job.axis;
  spec.sample_rate_hz = stream.sample_rate_hz();
  spec.datasets.push_back({std::string(capture::kTime), "s"});
  for (std::size_t i = 0; i < resolved.size(); ++i) {
    const auto& source = layout.sources[resolved[i].source];
    factors.push_back(unit_factor(stream.signals()[i].unit, source.unit));
    spec.datasets.push_back({source.dataset, source.unit});
  }
  spec.attributes["control"] = summary.control;
  spec.attributes["scope_interval_us"] = static_cast<std::int64_t>(job.interval_us);
  spec.attributes["recorded_by"] = std::string("drivecal capture");
  if (plan) {
    spec.attributes["program"] = plan->remote_path;
    spec.attributes["program_text"] = plan->program_text;
  }
  if (!sweep) {
    spec.attributes["traverse_feed_mm_per_min"] = summary.traverse_feed_mm_per_min;
    if (impulse_plan) {
      spec.attributes["program"] = impulse_plan->remote_path;
      spec.attributes["program_text"] = impulse_plan->program_text;
    }
  }
  if (traverse && spec.index_of(capture::kVelocity) >= spec.datasets.size()) {
    throw InputError("the scope layout records no velocity", "impulse traverse",
                     "an impulse run needs 'velocity' (docs/capture-format.md)");
  }
  capture::RunWriter run = writer.begin_run(summary.run, spec);
  log << "Recording run '" << summary.run << "' at " << spec.sample_rate_hz << " Hz, "
      << resolved.size() << " signals into " << job.output_file << "\n";

  // ---- start the test ------------------------------------------------------------------------
  if (sweep || traverse) {
    if (simulated_operator) {
      simulated_operator->command("select " + program_path);
      simulated_operator->command("start");
      log << "The simulated operator selected " << program_path << " and pressed cycle start\n";
      if (traverse) {
        log << "The simulated operator will hit the " << job.axis << " table " << job.hits
            << " times while it traverses at constant feed, asked one hit at a time\n";
      }
    } else if (sweep) {
      log << "At the machine: select " << program_path
          << " in program run (full sequence) and press NC start. Recording is running.\n";
    } else {
      log << "At the machine: select " << program_path
          << " in program run (full sequence) and press NC start. Then hit the " << job.axis
          << " table " << job.hits << " times along the axis, about " << job.hit_interval_s
          << " s apart, close to the nut: hit the table while it traverses at constant feed, "
             "not near the reversals; hits near a reversal are rejected automatically. "
             "Recording is running.\n";
    }
  } else if (simulated_operator) {
    std::ostringstream cmd;
    cmd << "hammer " << job.axis << " count=" << job.hits << " interval_s=" << job.hit_interval_s;
    simulated_operator->command(cmd.str());
    log << "The simulated operator swings the hammer at the " << job.axis << " table " << job.hits
        << " times\n";
  } else {
    log << "At the machine: hit the " << job.axis << " table " << job.hits
        << " times along the axis, about " << job.hit_interval_s
        << " s apart, close to the nut. Recording is running.\n";
  }

  // ---- record --------------------------------------------------------------------------------
  const double rate_hz = spec.sample_rate_hz;
  const double expected_s =
      sweep ? plan->nominal_duration_s
            : (traverse ? expected_traverse_s(*impulse_plan, job) + job.impulse_tail_s
                        : job.hits * job.hit_interval_s + job.impulse_tail_s);
  const double max_s = job.max_duration_s > 0 ? job.max_duration_s
                                              : (traverse ? impulse_plan->nominal_duration_s + 30.0
                                                          : expected_s * 1.6 + 30.0);
  ProgressBar progress(sweep ? "sweep  " : "impulse", expected_s);
  const std::size_t n_signals = resolved.size();
  std::vector<double> rows;
  std::uint64_t sample_index = 0;
  const bool programmed = sweep || traverse;
  bool program_started = !programmed;
  std::optional<double> end_at_s;  // stop recording at this time (tail after the end)
  double next_status_poll_s = 0.0;
  int hits_seen = 0;
  bool in_pulse = false;
  double last_pulse_end_s = -1e9;
  const std::size_t hammer_column = spec.index_of(capture::kHammerForce);
  // Traverse: where the axis is and whether it runs at constant feed, from the recorded signals.
  std::optional<TraverseMonitor> monitor;
  const std::size_t velocity_column = spec.index_of(capture::kVelocity);
  const std::size_t position_column = spec.index_of(capture::kPosition);
  const bool has_position = position_column < spec.datasets.size();
  if (traverse) {
    TraverseMonitorOptions o;
    o.sample_rate_hz = rate_hz;
    o.commanded_motor_speed_rad_per_s = impulse_plan->program.motor_speed_rad_per_s;
    o.lead_mm = summary.datasheet.screw_lead_mm;
    o.low_mm = impulse_plan->program.low_mm;
    o.high_mm = impulse_plan->program.high_mm;
    o.start_mm = impulse_plan->start_mm;
    monitor.emplace(o);
    log << "Hit placement: constant feed for " << kImpulsePlateauSettle_s << " s and "
        << job.impulse_window_s << " s of it left before the reversal; position from "
        << (has_position ? "the recorded position" : "the integrated velocity") << "\n";
  }
  // Live view (CaptureObserver).
  std::vector<std::string> columns;
  for (const auto& d : spec.datasets) columns.push_back(d.name);
  const std::size_t block_column = spec.index_of("block_number");
  std::optional<LivePlateaus> live_plateaus;
  if (observer && observer->on_plateau && plan && block_column < spec.datasets.size()) {
    live_plateaus.emplace(plan->program, rate_hz);
  }
  const std::size_t current_column = spec.index_of(capture::kCurrent);
  bool hit_pending = false;  // asked the simulated operator, not yet seen
  double hit_requested_s = 0.0;
  double last_hit_s = -1e9;
  double longest_hit_delay_s = 0.0;
  int hits_requested = 0;
  std::string stop_reason = "finished";
  bool complete = true;
  stop_request().store(false);
  try {
    while (true) {
      if (stop_request().load()) {
        stop_reason = "interrupted by the user";
        complete = false;
        break;
      }
      const auto& block = stream.next_block();
      sample_index += block.lost_before * block.samples_per_signal;
      if (monitor) monitor->skip(block.lost_before * block.samples_per_signal);
      rows.resize(block.samples_per_signal * (n_signals + 1));
      for (std::size_t k = 0; k < block.samples_per_signal; ++k) {
        double* row = rows.data() + k * (n_signals + 1);
        row[0] = static_cast<double>(sample_index + k) / rate_hz;
        for (std::size_t s = 0; s < n_signals; ++s) row[s + 1] = block.signal(s)[k] * factors[s];
        if (live_plateaus) {
          live_plateaus->add(row[block_column], row[velocity_column], row[current_column],
                             *observer);
        }
        if (monitor) {
          monitor->add(row[velocity_column],
                       has_position ? std::optional<double>(row[position_column]) : std::nullopt);
        }
        if (hammer_column < spec.datasets.size()) {
          // Live hit counter for progress and prompts: a rise above the threshold that is not
          // within the refractory time of the previous pulse's end.
          const double t_s = row[0];
          const double force_N = row[hammer_column];
          if (!in_pulse && force_N > kLiveHitThreshold_N) {
            in_pulse = true;
            if (t_s - last_pulse_end_s > kLiveHitRefractory_s) {
              if (hit_pending) {
                longest_hit_delay_s = std::max(longest_hit_delay_s, t_s - hit_requested_s);
                hit_pending = false;
              }
              last_hit_s = t_s;
              // On a traverse only hits on the constant feed with the window before the
              // reversal count.
              const bool counts = !monitor || (monitor->on_plateau() &&
                                               monitor->remaining_s() >= job.impulse_window_s);
              LiveHit live_hit;
              live_hit.t_s = t_s;
              live_hit.counted = counts;
              if (counts) {
                ++hits_seen;
                if (!simulated_operator && hits_seen < job.hits) {
                  log << "\nhit " << hits_seen << " of " << job.hits << " recorded\n";
                }
              } else {
                ++summary.hits_off_plateau;
                char line[200];
                if (monitor->on_plateau()) {
                  std::snprintf(line, sizeof line,
                                "\nhit at %.2f s too close to a reversal (%.2f s of constant "
                                "feed left, %.2f s needed): not counted, hit again\n",
                                t_s, monitor->remaining_s(), job.impulse_window_s);
                } else {
                  std::snprintf(line, sizeof line,
                                "\nhit at %.2f s while the axis was not at constant feed: not "
                                "counted, hit again\n",
                                t_s);
                }
                log << line;
                live_hit.note = line;
                while (!live_hit.note.empty() && live_hit.note.back() == '\n') {
                  live_hit.note.pop_back();
                }
                if (!live_hit.note.empty() && live_hit.note.front() == '\n') {
                  live_hit.note.erase(0, 1);
                }
              }
              if (observer && observer->on_hit) observer->on_hit(live_hit);
            }
          } else if (in_pulse && force_N < 0.5 * kLiveHitThreshold_N) {
            in_pulse = false;
            last_pulse_end_s = t_s;
          }
        }
      }
      run.append_rows(rows);
      if (observer && observer->on_rows) observer->on_rows(columns, rows);
      sample_index += block.samples_per_signal;
      const double t_s = static_cast<double>(sample_index) / rate_hz;

      if (programmed && t_s >= next_status_poll_s) {
        next_status_poll_s = t_s + 0.25;
        const auto status = control.program_status();
        if (status == lsv2::ProgramStatus::kStarted) program_started = true;
        if (program_started && !end_at_s) {
          if (status == lsv2::ProgramStatus::kFinished) {
            end_at_s = t_s + 0.5;
            if (traverse && hits_seen < job.hits) {
              end_at_s = t_s + 0.2;
              stop_reason = "the traverse program ended before all hits were in";
              complete = false;
            }
          } else if (status == lsv2::ProgramStatus::kCancelled ||
                     status == lsv2::ProgramStatus::kError ||
                     status == lsv2::ProgramStatus::kInterrupted) {
            end_at_s = t_s + 0.2;
            stop_reason = "the program stopped before its end";
            complete = false;
          }
        }
      }
      if (!sweep && !end_at_s && hits_seen >= job.hits) end_at_s = t_s + job.impulse_tail_s;
      // Traverse: ask the simulated operator for the next hit once the axis has settled on the
      // constant feed, the rhythm allows it, and the hit (after its delay) and its window fit
      // before the reversal.
      if (traverse && simulated_operator && program_started && !end_at_s && hits_seen < job.hits) {
        const double delay_s = std::max(kInitialHitDelay_s, kHitDelayMargin * longest_hit_delay_s);
        if (hit_pending && t_s - hit_requested_s > delay_s + kHitRequestTimeout_s) {
          log << "\nthe hit asked for at " << hit_requested_s
              << " s did not show in the hammer force: asking again\n";
          hit_pending = false;
        }
        const double settle_s = hits_requested == 0 ? kFirstHitPlateau_s : kImpulsePlateauSettle_s;
        if (!hit_pending && monitor->plateau_s() >= settle_s &&
            t_s - last_hit_s >= job.hit_interval_s &&
            monitor->remaining_s() >= delay_s + job.impulse_window_s) {
          simulated_operator->command("hammer " + job.axis + " count=1");
          hit_pending = true;
          hit_requested_s = t_s;
          ++hits_requested;
        }
      }
      if (end_at_s && t_s >= *end_at_s) break;
      if (t_s > max_s) {
        stop_reason = sweep ? "timed out waiting for the program to finish"
                            : "timed out waiting for the hits";
        complete = false;
        break;
      }
      std::ostringstream status;
      if (sweep) {
        status << (program_started ? "running" : "waiting for cycle start");
      } else if (traverse && !program_started) {
        status << "waiting for cycle start";
      } else {
        status << "hits " << hits_seen << "/" << job.hits;
      }
      progress.update(programmed && !program_started ? 0.0 : t_s, status.str());
    }
  } catch (const Error& e) {
    // Keep what was recorded: the run is finished as incomplete, then the error goes on.
    stop_reason = std::string("recording failed: ") + e.what();
    complete = false;
    try {
      run.finish({false,
                  stop_reason,
                  {{"lost_blocks", static_cast<std::int64_t>(stream.stats().lost_blocks)}}});
    } catch (const Error&) {
      // The run writer keeps what was flushed; the original error is the one to report.
    }
    progress.finish("failed");
    throw;
  }
  if (live_plateaus) live_plateaus->finish(*observer);
  summary.lost_blocks = stream.stats().lost_blocks;
  stream.stop();
  if (sweep && simulated_operator && !complete) {
    try {
      simulated_operator->command("stop");
    } catch (const Error&) {
    }
  }
  // The traverse runs on after the last hit: stop it (the program would end by itself later).
  if (traverse && program_started) {
    if (simulated_operator) {
      try {
        simulated_operator->command("stop");
        log << "The simulated operator stopped " << program_path << "\n";
      } catch (const Error&) {
      }
    } else {
      log << "At the machine: stop " << program_path << " (NC stop) if it is still running.\n";
    }
  }
  if (traverse && simulated_operator) {
    log << "Asked for " << hits_requested << " hits; longest delay to the hit "
        << longest_hit_delay_s << " s\n";
  }
  summary.samples = run.samples();
  summary.sample_rate_hz = rate_hz;
  summary.duration_s = static_cast<double>(sample_index) / rate_hz;
  summary.complete = complete;
  summary.stop_reason = stop_reason;
  capture::RunEnd end;
  end.complete = complete;
  end.stop_reason = stop_reason;
  end.statistics["lost_blocks"] = static_cast<std::int64_t>(summary.lost_blocks);
  end.statistics["duplicate_blocks"] = static_cast<std::int64_t>(stream.stats().duplicate_blocks);
  run.finish(end);
  progress.finish(complete ? "done" : stop_reason);
  scope.disconnect();
  control.disconnect();

  analyse_recorded_run(job.output_file, summary, plan ? &*plan : nullptr);
  return summary;
}

}  // namespace drivecal::acquire
