#pragma once
// Shared pieces of the monitor's tests: a three-axis profile (the contract example's axis as X, Y
// and Z), virtual-tnc's scope channel list written out by hand (so the tests link no tncserver /
// sim), and synthetic scope samples of a machine following the synthetic process.

#include <vector>

#include "drivecal/lsv2/scope.hpp"
#include "drivecal/monitor/monitor_scope.hpp"
#include "drivecal/process/process_data.hpp"
#include "drivecal/profile/profile.hpp"

namespace drivecal::monitor::testing {

profile::Profile three_axis_profile();

// R_OC of virtual-tnc (docs/lsv2.md "Scope"): channels 0..9; without_optional leaves out the
// spindle angle label and the F dyn / M cut channels.
std::vector<lsv2::ChannelDescription> virtual_tnc_channels(bool without_optional = false);

// The machine at nominal time t·override on the synthetic process (positions, block number,
// spindle at the process's speed, feed currents holding the friction only; no cutting load).
RawSample synthetic_sample(const process::ProcessData& data, double t_s, double override_fraction,
                           const profile::Profile& profile);

}  // namespace drivecal::monitor::testing
