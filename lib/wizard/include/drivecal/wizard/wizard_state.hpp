#pragma once
// The wizard's progress, kept in the capture file itself (group /wizard, docs/capture-format.md
// "The wizard's progress"), so that running the wizard again on the file continues where it
// stopped. The recorded runs are the capture's own; /wizard only says which run of each step was
// accepted and what the later steps wrote.

#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace drivecal::wizard {

inline constexpr int kWizardStateVersion = 1;

struct AxisProgress {
  std::string sweep_run;    // the accepted sweep run; empty: not yet
  std::string impulse_run;  // the accepted impulse run; empty: not yet
  friend bool operator==(const AxisProgress&, const AxisProgress&) = default;
};

struct WizardState {
  std::string control;            // identity of the control at the connect step
  std::string host;               // "" for a local virtual-tnc
  int port = 19000;               // the control's LSV-2 port (with host)
  std::vector<std::string> axes;  // the axes being commissioned, in order
  std::map<std::string, AxisProgress> progress;
  std::string profile_file;      // written by the fit step (empty: not yet fitted)
  std::string report_directory;  // the refit report's directory
  bool fit_accepted = false;     // the fit and its bandwidth were accepted
  bool exported = false;         // the profile was checked and exported
  bool finished = false;         // the monitor command was given
  std::string updated_utc;       // when this was last written (set by write_wizard_state)

  // The next step's name ("connect", "sweep X", "impulse X", "fit", "export", "monitor",
  // "finished"), for messages.
  std::string next_step() const;
  friend bool operator==(const WizardState&, const WizardState&) = default;
};

// The step the wizard runs next for `state`, leaving out the steps in `skipped` (e.g. "sweep Y",
// skipped by the user in this session): "connect", "sweep X", "impulse X", "fit", "export",
// "monitor" or "finished". The fit follows the recordings even when some were skipped.
std::string next_wizard_step(const WizardState& state, const std::set<std::string>& skipped);

// The state in `capture_file`'s /wizard group; nullopt if the file does not exist or has none.
// InputError if /wizard is malformed (naming the attribute).
std::optional<WizardState> read_wizard_state(const std::filesystem::path& capture_file);

// Writes `state` into /wizard (created or replaced attribute by attribute). The capture must
// exist and must not be open for recording; a capture left by a killed writer is recovered first
// (capture::CaptureWriter::open).
void write_wizard_state(const std::filesystem::path& capture_file, WizardState state);

}  // namespace drivecal::wizard
