#pragma once
// Reconstruction of a quantised angle record from its level crossings
// (docs/friction-identification.md, "Pre-sliding"). A position recorded in counts of q (encoder,
// linear scale, or the control's display resolution) is a staircase: at creep speeds it holds one
// level for many samples and then steps by one count. Between two steps the true angle is
// unknown within the level's cell (±q/2), but at a step it crosses the boundary between the two
// levels. The reconstruction anchors the angle at every change of the record, half-way between
// the two samples, to the mean of the two levels, and between the anchors:
//   - crossing from one boundary to the next (monotone motion across the level): linear, exact
//     at the anchors for motion monotone over a few counts (the edge-timing principle of encoder
//     velocity measurement);
//   - leaving through the boundary it entered by (a turning point inside the level): a cubic
//     Hermite bump with the slopes of the neighbouring pieces, a smooth reversal;
//   - a level held for one sample only (a count or more per sample): the sample is kept;
// and every reconstructed sample is clamped to the cell of its recorded level, where the angle
// was. Chatter between two levels anchors the angle at their boundary.
//
// Why it matters: a zero-phase smoothing of the staircase leaves velocity bursts at every count
// step. In the pre-sliding fit they are errors in the regressor of σ1 (the bristle rate), which
// attenuate σ1 towards zero and make it look well determined (virtual-tnc's 0.1 µm position:
// σ1 0.7 ± 0.3 with truth 3).

#include <cstddef>
#include <span>
#include <vector>

#include "drivecal/identify/segmentation.hpp"

namespace drivecal::identify {

// Fraction of consecutive sample pairs inside `ranges` whose values are exactly equal (0 for
// fewer than two samples). A quantised record at creep speeds repeats values; a record carried
// in floating point with any noise does not.
double repeated_sample_fraction(std::span<const double> x, std::span<const SampleRange> ranges);

// The level-crossing reconstruction of x (same length). Samples before the first change and
// after the last change keep their values. A record without changes is returned as it is.
std::vector<double> level_crossing_interpolation(std::span<const double> x);

}  // namespace drivecal::identify
