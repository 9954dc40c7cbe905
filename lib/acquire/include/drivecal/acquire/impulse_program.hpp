#pragma once
// The NC program of an impulse test on a moving axis (docs/capture-format.md, "Impulse runs"):
// the axis traverses back and forth between travel_min + margin and travel_max − margin at one
// slow constant feed, so that the hammer hits the table while the friction slides (docs/frf.md,
// "Hits on a moving axis"). Each pass is one G01 block; the reversals are exact stops.

#include <string>
#include <vector>

namespace drivecal::acquire {

struct TraverseProgramOptions {
  char axis = 'X';                    // the axis moved: 'X', 'Y' or 'Z'
  double travel_min_mm = -200.0;      // usable travel of the axis (software limits), negative end
  double travel_max_mm = 200.0;       // positive end
  double travel_margin_mm = 5.0;      // distance kept from both travel ends (the reversal points)
  double start_mm = 0.0;              // axis position when the program starts
  double lead_mm = 10.0;              // screw lead l: motor angle 2π per lead of travel
  double feed_mm_per_min = 1000.0;    // the traverse feed F
  double rapid_mm_per_min = 30000.0;  // rapid feed (the feed must not exceed it)
  double acceleration_mm_per_s2 = 2500.0;  // the interpolator's path acceleration
  int passes = 4;                          // one-way constant-feed strokes, 1..10000
  // Throws InputError naming the violated field ("TraverseProgramOptions.<field>").
  void validate() const;
};

// One stroke at the traverse feed.
struct TraversePass {
  int direction = 0;  // +1 toward positive axis positions, −1 back
  double from_mm = 0.0;
  double to_mm = 0.0;
  long block_number = 0;    // its G01 block, as the control reports it
  double start_s = 0.0;     // nominal, from program start at 100 % override
  double duration_s = 0.0;  // nominal, with the acceleration and braking ramps
  double constant_s = 0.0;  // of that at constant feed
};

struct TraverseProgram {
  std::string program_name;  // "IMPULSEX"
  std::string file_name;     // "IMPULSEX.I"
  std::string text;          // the ISO NC program (Heidenhain ISO style), ends with M30
  double low_mm = 0.0;       // reversal points: travel_min + margin and travel_max − margin
  double high_mm = 0.0;
  double feed_mm_per_min = 0.0;        // as written
  double motor_speed_rad_per_s = 0.0;  // |Ω| at that feed, 2π·F/(60·l)
  double full_pass_constant_s = 0.0;   // constant-feed time of a pass from end to end
  std::vector<TraversePass> passes;    // in time order (the first starts at start_mm)
  double duration_s = 0.0;             // nominal at 100 % override
};

// Generates the traverse program: an optional G00 into [low, high] when the start lies outside,
// then `passes` G01 strokes, the first from the start to the farther reversal point, M30.
// Throws InputError if the options are invalid.
TraverseProgram make_traverse_program(const TraverseProgramOptions& options);

}  // namespace drivecal::acquire
