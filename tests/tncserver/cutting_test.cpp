// virtual-tnc's cutting job in the server: the dynamometer and cutting-torque scope channels,
// the operator's job / event commands, and the simulation runner feeding the ring.

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "drivecal/lsv2/scope.hpp"
#include "drivecal/sim/machine_definition.hpp"
#include "drivecal/tncserver/operator_console.hpp"
#include "drivecal/tncserver/scope_channels.hpp"
#include "drivecal/tncserver/simulation_runner.hpp"
#include "fake_machine.hpp"

namespace drivecal::tncserver {
namespace {

// One-line job: the seed paper's Fig. 3 slot (D20, two flutes, Al7075-T6).
std::string job_line() {
  const nlohmann::json job = {{"format", "drivecal-cutting-job"},
                              {"stock_mm", {0, -30, -20, 200, 30, 0}},
                              {"material", "Al7075-T6"},
                              {"coefficients",
                               {{"Ktc_N_per_mm2", 796},
                                {"Krc_N_per_mm2", 168},
                                {"Kac_N_per_mm2", 222},
                                {"Kte_N_per_mm", 27.7},
                                {"Kre_N_per_mm", 30.8},
                                {"Kae_N_per_mm", 1.8}}},
                              {"tools",
                               {{"format", "drivecal-tools"},
                                {"version", 1},
                                {"tools",
                                 {{{"id", 1},
                                   {"type", "flat"},
                                   {"diameter_mm", 20},
                                   {"flutes", 2},
                                   {"helix_deg", 30},
                                   {"flute_length_mm", 30}}}}}}};
  return "job " + job.dump();
}

constexpr const char* kSlot =
    "%SLOT G71 *\nN10 G90 G17 *\nN20 T1 M6 *\nN30 S1000 M3 *\nN40 G00 X-15 Y0 Z5 *\n"
    "N50 G01 Z-4 F1000 *\nN60 G01 X30 F400 *\nN70 G00 Z5 *\nN80 M30 *\nN99999 %SLOT G71 *\n";

struct Rig {
  Rig() {
    install_default_files(files);
    files.write_file("TNC:\\nc_prog\\SLOT.I", kSlot, true);
  }
  OemPlc plc{itnc_system_parameters()};
  FileSystem files;
  MachineParameters parameters;
  SimulationRunner runner{sim::default_machine(), plc};
  VirtualControl control{ControlIdentity{}, files, plc, parameters, runner};
  OperatorConsole console{control};
  std::string run(const std::string& line) {
    bool quit = false;
    return console.execute(line, quit);
  }
};

bool starts_with(const std::string& s, const std::string& p) { return s.rfind(p, 0) == 0; }

TEST(CuttingScopeChannels, ListTheDynamometerAndTheCuttingTorqueAfterTheExistingChannels) {
  const auto channels = scope_channels();
  ASSERT_EQ(channels.size(), 10u);
  EXPECT_EQ(channels[8].number, 8);
  EXPECT_EQ(channels[8].name, "F dyn");
  EXPECT_EQ(channels[9].name, "M cut");
  auto ring_of = [](const lsv2::ScopeSignal& s) {
    const auto r = resolve_scope_signal(s);
    return std::holds_alternative<ScopeSignalSpec>(r)
               ? static_cast<int>(std::get<ScopeSignalSpec>(r).ring)
               : -1;
  };
  EXPECT_EQ(ring_of(lsv2::ScopeSignal::axis(8, 0)), static_cast<int>(RingSignal::kDynamometerX));
  EXPECT_EQ(ring_of(lsv2::ScopeSignal::axis(8, 1)), static_cast<int>(RingSignal::kDynamometerY));
  EXPECT_EQ(ring_of(lsv2::ScopeSignal::axis(8, 2)), static_cast<int>(RingSignal::kDynamometerZ));
  EXPECT_EQ(ring_of(lsv2::ScopeSignal::axis(8, 3)), -1);
  EXPECT_EQ(ring_of(lsv2::ScopeSignal::whole_channel(9)),
            static_cast<int>(RingSignal::kCuttingTorque));
  // The existing channels keep their numbers.
  EXPECT_EQ(ring_of(lsv2::ScopeSignal::whole_channel(6)),
            static_cast<int>(RingSignal::kHammerForce));
  EXPECT_EQ(itnc_system_parameters().number_of_scope_channels, 10);
}

TEST(CuttingOperator, SetsUpAJobAddsEventsAndReportsIt) {
  Rig rig;
  EXPECT_EQ(rig.run("job"), "ok job none");
  EXPECT_EQ(rig.run(job_line()), "ok job tools=1 events=0");
  const std::string status = rig.run("job");
  EXPECT_TRUE(starts_with(status, "ok job material=Al7075-T6 tools=1 tool=")) << status;
  EXPECT_EQ(rig.run("event tooth_breakage tooth=1 block=60"), "ok event tooth_breakage");
  EXPECT_EQ(rig.run("event chatter t_s=100 end_t_s=200 stiffness_factor=0.3"), "ok event chatter");
  EXPECT_NE(rig.run("job").find("events=0/2"), std::string::npos);
  const std::string bad = rig.run("event earthquake");
  EXPECT_TRUE(starts_with(bad, "error event: field 'type'")) << bad;
  const std::string bad_key = rig.run("event chatter tooth=2");
  EXPECT_NE(bad_key.find("'tooth'"), std::string::npos) << bad_key;
  const std::string bad_job = rig.run("job {\"stock_mm\": [0, 0, 0, 1, 1]}");
  EXPECT_TRUE(starts_with(bad_job, "error job: field 'stock_mm'")) << bad_job;
  EXPECT_TRUE(starts_with(rig.run("job nonsense"), "error job expects"));
  EXPECT_EQ(rig.run("job clear"), "ok job cleared");
  EXPECT_EQ(rig.run("job"), "ok job none");
  EXPECT_TRUE(starts_with(rig.run("event tip_loss"), "error event: no job is set up"));
}

TEST(CuttingOperator, RefusesAJobOnAMachineWithoutACuttingProcess) {
  testing::FakeMachine fake;
  OemPlc plc{itnc_system_parameters()};
  FileSystem files;
  MachineParameters parameters;
  VirtualControl control{ControlIdentity{}, files, plc, parameters, fake};
  OperatorConsole console{control};
  bool quit = false;
  EXPECT_TRUE(starts_with(console.execute(job_line(), quit), "error job: this machine has no"));
}

TEST(CuttingRunner, TheRingCarriesTheDynamometerAndTheCuttingTorqueOfTheSlot) {
  Rig rig;
  ASSERT_EQ(rig.run(job_line()), "ok job tools=1 events=0");
  ASSERT_TRUE(starts_with(rig.run("select TNC:\\nc_prog\\SLOT.I"), "ok selected"));
  ASSERT_EQ(rig.run("start"), "ok started");
  // Rapid, plunge and 25 mm of slot at 400 mm/min.
  rig.runner.advance(6.0);
  const sim::Signals& s = rig.runner.machine().signals();
  ASSERT_EQ(s.block_number, 60);
  ASSERT_TRUE(s.cutting.engaged);
  const SampleRing& ring = rig.runner.ring();
  const std::size_t n = 5000;  // the last 0.5 s
  std::vector<std::int32_t> fy(n), torque(n);
  ASSERT_TRUE(ring.gather(ring.end() - n, 1, RingSignal::kDynamometerY, fy));
  ASSERT_TRUE(ring.gather(ring.end() - n, 1, RingSignal::kCuttingTorque, torque));
  double mean_fy = 0.0, mean_torque = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    mean_fy += fy[i] * ring_factor(RingSignal::kDynamometerY) / n;
    mean_torque += torque[i] * ring_factor(RingSignal::kCuttingTorque) / n;
  }
  // A 4 mm × 20 mm slot at 0.2 mm/tooth in aluminium: a few hundred newtons across the feed
  // and about 10 N·m (K_tc·a·f_t·D/2·N/π).
  EXPECT_GT(std::abs(mean_fy), 200.0);
  EXPECT_GT(mean_torque, 5.0);
  EXPECT_LT(mean_torque, 20.0);
  EXPECT_NE(rig.run("job").find("engaged=1"), std::string::npos);
}

TEST(CuttingRunner, ACutIntoTheFixtureIsAnNcErrorWithItsReason) {
  Rig rig;
  rig.files.write_file("TNC:\\nc_prog\\PLUNGE.I",
                       "%P G71 *\nN10 G90 *\nN20 T1 M6 *\nN30 S3000 M3 *\nN40 G00 X50 Y0 Z5 *\n"
                       "N50 G01 Z-25 F600 *\nN60 M30 *\nN99999 %P G71 *\n",
                       true);
  ASSERT_EQ(rig.run(job_line()), "ok job tools=1 events=0");
  ASSERT_TRUE(starts_with(rig.run("select TNC:\\nc_prog\\PLUNGE.I"), "ok selected"));
  ASSERT_EQ(rig.run("start"), "ok started");
  rig.runner.advance(6.0);
  const ControlSnapshot snap = rig.runner.snapshot();
  EXPECT_EQ(snap.state, ProgramRunState::kError);
  ASSERT_EQ(snap.errors.size(), 1u);
  EXPECT_EQ(snap.errors[0].number, 2003);
  EXPECT_NE(snap.errors[0].text.find("Tool collision in block 50"), std::string::npos)
      << snap.errors[0].text;
  EXPECT_NE(rig.run("job").find("failed=1"), std::string::npos);
}

}  // namespace
}  // namespace drivecal::tncserver
