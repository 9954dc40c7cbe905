#pragma once
// The impulse test hit by hit: keeps the recorded rows in memory, and once a hit's analysis
// window has been recorded judges the hits so far with the FRF's own rules (frf::analyse_hits,
// frf::estimate_frf) and prints each new hit's decision with the running coherence.

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "drivecal/acquire/capture_job.hpp"
#include "drivecal/capture/axis_parameters.hpp"
#include "drivecal/wizard/quality_gates.hpp"
#include "drivecal/wizard/terminal.hpp"

namespace drivecal::wizard {

class LiveImpulseView {
 public:
  LiveImpulseView(std::string axis, const capture::AxisParameters& datasheet, Terminal& terminal,
                  const GateOptions& gates);
  // The observer to pass to run_capture (refers to this object).
  acquire::CaptureObserver observer();
  // The coherence over all accepted hits of the record so far (nullopt: fewer than 2 accepted).
  const std::optional<CoherenceCheck>& coherence() const { return coherence_; }

 private:
  void add_rows(const std::vector<std::string>& columns, const std::vector<double>& rows);
  void hit_seen(const acquire::LiveHit& hit);
  void analyse();
  std::string line_start() const;

  std::string axis_;
  capture::AxisParameters datasheet_;
  Terminal& terminal_;
  GateOptions gates_;
  double sample_rate_hz_ = 0;
  std::vector<double> time_s_, current_A_, velocity_, force_N_;
  std::vector<double> pending_hits_s_;  // seen, not yet judged
  std::set<long> reported_ms_;          // trigger times of the hits already reported
  std::optional<CoherenceCheck> coherence_;
};

}  // namespace drivecal::wizard
