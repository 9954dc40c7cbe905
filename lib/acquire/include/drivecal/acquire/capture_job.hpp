#pragma once
// `drivecal capture sweep|impulse`: one recorded test of one axis into a capture run.
//
//   sweep:   generate the sweep program, upload it, have it started (the simulated operator of a
//            local virtual-tnc, or the person at the machine), record the scope until the program
//            has finished, write the run and summarise the plateaus found by NC block.
//   impulse: generate and upload a traverse program that moves the axis back and forth at a slow
//            constant feed, have it started, and record while the hammer hits the moving table
//            until the requested hits are in, then stop the program. The simulated operator of a
//            local virtual-tnc is asked for one hit at a time, only on a constant-feed stretch
//            with the analysis window's travel left before the next reversal; the person at a
//            real machine is told to hit away from the reversals (docs/capture-format.md,
//            "Impulse runs"). With traverse_feed_mm_per_min = 0 the axis stands still.
//
// Ctrl-C (SIGINT/SIGTERM) ends recording early and keeps everything recorded as a valid run
// marked incomplete; a killed process leaves a file readable by HDF5 tools, missing at most the
// last flush interval.

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "drivecal/capture/axis_parameters.hpp"
#include "drivecal/capture/run_kind.hpp"

namespace drivecal::acquire {

// Where the control is. Without a host a local virtual-tnc is started.
struct ControlTarget {
  std::string host;  // empty: start a local virtual-tnc and say so
  std::uint16_t port = 19000;
  std::string local_machine_file;            // --machine for the local virtual-tnc
  std::vector<std::string> local_arguments;  // further virtual-tnc arguments (tests)
  double timeout_s = 10.0;                   // deadline of one exchange with the control
};

// Datasheet values of the axis: given values win, then a machine-data file, then the control's
// machine parameters (where it offers them); a value found nowhere is an error naming it.
struct DatasheetSource {
  std::optional<double> torque_constant_Nm_per_A;
  std::optional<double> screw_lead_mm;
  std::optional<double> efficiency;
  std::string machine_data_file;  // {"axes": {"X": {"torque_constant_Nm_per_A": ..., ...}}}
};

struct CaptureJob {
  capture::RunKind kind = capture::RunKind::kSweep;
  std::string axis = "X";
  std::string output_file;
  std::string run_name;  // empty: "<kind>_<axis>_<n>", the next free n
  DatasheetSource datasheet;
  std::uint32_t interval_us = 100;  // scope interval: 100 us = 10 kHz
  std::string scope_map_file;       // JSON scope layout (scope_layout.hpp); empty: default
  double flush_interval_s = 0.5;    // crash safety: data older than this is on disk
  // sweep
  int speeds = 8;          // plateau speeds per direction
  double plateau_s = 0.6;  // minimum plateau duration
  // Axis limits for the sweep and traverse programs; unset: the control's machine parameters
  // (docs/lsv2.md, "Machine parameters"), else an error asking for them.
  std::optional<double> travel_min_mm;
  std::optional<double> travel_max_mm;
  std::optional<double> rapid_mm_per_min;
  std::optional<double> acceleration_mm_per_s2;
  std::optional<double> max_feed_mm_per_min;  // highest programmable feed (top plateau)
  // impulse
  int hits = 5;                 // hits wanted (on a traverse: on constant feed, see below)
  double hit_interval_s = 2.0;  // the simulated operator's rhythm (least time between hits)
  // Feed of the traverse during the hits (docs/frf.md, "Hits on a moving axis"); 0: the axis
  // stands still in position control, where pre-sliding friction carries part of each blow.
  double traverse_feed_mm_per_min = 1000.0;
  // Time at constant feed a hit needs after it before the next reversal: the FRF's analysis
  // window with margin.
  double impulse_window_s = 1.2;
  double impulse_tail_s = 1.5;  // recorded after the last hit
  double max_duration_s = 0.0;  // 0: from the job (program duration or hits) with margin

  void validate() const;  // InputError naming the option
};

struct PlateauSummary {
  int direction = 0;                      // +1 / -1
  double nominal_velocity_rad_per_s = 0;  // planned
  double mean_velocity_rad_per_s = 0;     // measured over the plateau's middle
  double mean_current_A = 0;
  double std_current_A = 0;
  std::size_t samples = 0;
};

// One hit as the FRF estimation judges it (frf::analyse_hits, docs/frf.md "Hit rejection").
struct HitSummary {
  double t_s = 0;  // trigger time after the run's first sample
  double peak_force_N = 0;
  // Mean motor velocity over the span before the hit (frf's pre-hit span), if the run has it.
  std::optional<double> pre_hit_velocity_rad_per_s;
  bool accepted = false;    // the FRF averages this hit
  bool double_hit = false;  // rejected: a second pulse follows within the hit
  bool overload = false;    // rejected: the force is clipped at the sensor's full scale
  std::string verdict;      // the rejection reason with its numbers, or a note on an accepted hit
};

struct CaptureSummary {
  std::string file;
  std::string run;
  std::string control;  // control identity
  bool local_control = false;
  bool complete = false;
  std::string stop_reason;
  std::size_t samples = 0;
  double sample_rate_hz = 0;
  double duration_s = 0;
  std::uint64_t lost_blocks = 0;
  capture::AxisParameters datasheet;
  std::vector<PlateauSummary> plateaus;  // sweep
  std::size_t ramps = 0;                 // sweep: acceleration segments seen
  double presliding_amplitude_um = 0;    // sweep
  std::vector<HitSummary> hits;          // impulse
  double traverse_feed_mm_per_min = 0;   // impulse: the traverse feed, 0 at standstill
  // impulse on a traverse: hits seen near a reversal or off the constant feed, not counted
  // toward the hits wanted (the FRF estimation rejects them if their window holds a reversal).
  std::size_t hits_off_plateau = 0;

  void print(std::ostream& out) const;
};

// A hit the live counter saw in the hammer force while recording. The FRF's own hit finder and
// rules judge every hit afterwards (frf::analyse_hits); this is what the recording loop knew.
struct LiveHit {
  double t_s = 0;        // first sample above the live threshold, from the start of the run
  bool counted = false;  // counts toward CaptureJob::hits
  std::string note;      // why it was not counted (near a reversal, off the constant feed)
};

// Optional callbacks into the recording loop (the wizard's live view). Each is called on the
// recording thread; it must return quickly (the scope stream waits), and may be empty.
struct CaptureObserver {
  // After each recorded block: `columns` are "time" and the run's datasets in order, `rows` the
  // block's rows in that order (row-major, in the run's units).
  std::function<void(const std::vector<std::string>& columns, const std::vector<double>& rows)>
      on_rows;
  // Sweep: a planned plateau's blocks ended; its means over the samples within 3 % of the planned
  // speed (20 ms running mean). `index` counts plateaus from 0 of `count` planned.
  std::function<void(const PlateauSummary& plateau, std::size_t index, std::size_t count)>
      on_plateau;
  // Impulse: a hit seen by the live counter.
  std::function<void(const LiveHit& hit)> on_hit;
};

// Set to true (e.g. by a signal handler) to end recording early.
std::atomic<bool>& stop_request() noexcept;
// Installs SIGINT/SIGTERM handlers that set stop_request().
void install_stop_handlers();

// Runs the job; progress and prompts go to `log` (and the progress bar to stderr). `observer`
// (optional) follows the recording live.
CaptureSummary run_capture(const ControlTarget& target, const CaptureJob& job, std::ostream& log,
                           const CaptureObserver* observer = nullptr);

}  // namespace drivecal::acquire
