#pragma once
// The traverse program of an impulse test of one axis (impulse_program.hpp), planned from the
// job, the axis's datasheet and the control's limits, ready to upload.

#include <string>

#include "drivecal/acquire/capture_job.hpp"
#include "drivecal/acquire/impulse_program.hpp"
#include "drivecal/capture/axis_parameters.hpp"

namespace drivecal::lsv2client {
class Client;
}

namespace drivecal::acquire {

// Time the axis needs at constant feed before a hit may be asked for: the measured velocity must
// have stayed on the plateau this long (the previous hit's disturbance has died away).
inline constexpr double kImpulsePlateauSettle_s = 0.2;
// The first hit waits longer: the record before it is the FRF estimation's output noise record,
// and the structure rings for a while after the start (docs/frf.md, "Output noise").
inline constexpr double kFirstHitPlateau_s = 1.0;
// Assumed time from asking the simulated operator for a hit to the hit showing in the record
// (reaction time 0.3 s plus the scope stream's delay) until one has been measured.
inline constexpr double kInitialHitDelay_s = 1.0;

struct ImpulsePlan {
  std::string remote_path;   // TNC:\nc_prog\IMPULSEX.I
  std::string program_text;  // ISO program
  TraverseProgram program;
  double start_mm = 0;  // axis position when the program starts (the control's, at planning)
  double nominal_duration_s = 0;
  int hits_per_pass = 0;  // hits one full pass holds at the job's rhythm (planning estimate)
};

// Travel limits, rapid feed and acceleration as the control states them (machine parameters
// where it has them, docs/lsv2.md) unless the job gives them; the current axis position is the
// start. Enough passes for the job's hits at its rhythm, twice over (hits near a reversal are
// not asked for, a person at the machine may hit late). Throws InputError when a pass at the
// traverse feed is too short to hold one hit with its window before the reversal, naming the
// options that help.
ImpulsePlan plan_impulse(const CaptureJob& job, const capture::AxisParameters& datasheet,
                         lsv2client::Client& control);

}  // namespace drivecal::acquire
