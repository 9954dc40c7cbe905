// The wizard's step machine and its state in the capture file (/wizard).
#include "drivecal/wizard/wizard_state.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <sstream>

#include "drivecal/capture/capture_reader.hpp"
#include "drivecal/capture/capture_writer.hpp"
#include "drivecal/core/error.hpp"
#include "drivecal/wizard/wizard.hpp"

namespace drivecal::wizard {
namespace {
namespace fs = std::filesystem;

class WizardStateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("drivecal_wizard_state_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    file_ = dir_ / "cap.h5";
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A capture with axis X and the given runs (kind, complete), 100 rows each.
  void make_capture(const std::vector<std::pair<capture::RunKind, bool>>& runs) {
    auto writer = capture::CaptureWriter::create(file_, "test mill", {{"X", {1.2, 10.0, 0.9}}});
    int n = 0;
    for (const auto& [kind, complete] : runs) {
      capture::RunSpec spec;
      spec.kind = kind;
      spec.axis = "X";
      spec.sample_rate_hz = 1000.0;
      spec.datasets = {{"time", "s"}, {"current", "A"}, {"velocity", "rad/s"}};
      if (kind == capture::RunKind::kSweep) spec.datasets.push_back({"position", "mm"});
      if (kind == capture::RunKind::kImpulse) spec.datasets.push_back({"hammer_force", "N"});
      const std::string name = std::string(capture::to_string(kind)) + "_X_" + std::to_string(++n);
      auto run = writer.begin_run(name, spec);
      for (int k = 0; k < 100; ++k) {
        run.append_row(std::array<double, 4>{k * 1e-3, 0.1, 1.0, 0.0});
      }
      run.finish({complete, complete ? "finished" : "interrupted by the user", {}});
    }
  }

  fs::path dir_;
  fs::path file_;
};

TEST(WizardSteps, FollowTheCommissioningOrderAndSkippedSteps) {
  WizardState s;
  EXPECT_EQ(s.next_step(), "connect");
  s.axes = {"X", "Y"};
  EXPECT_EQ(s.next_step(), "sweep X");
  s.progress["X"].sweep_run = "sweep_X_1";
  EXPECT_EQ(s.next_step(), "impulse X");
  s.progress["X"].impulse_run = "impulse_X_1";
  EXPECT_EQ(s.next_step(), "sweep Y");
  EXPECT_EQ(next_wizard_step(s, {"sweep Y"}), "impulse Y");
  EXPECT_EQ(next_wizard_step(s, {"sweep Y", "impulse Y"}), "fit");
  s.progress["Y"] = {"sweep_Y_1", "impulse_Y_2"};
  EXPECT_EQ(s.next_step(), "fit");
  s.fit_accepted = true;
  EXPECT_EQ(s.next_step(), "export");
  s.exported = true;
  EXPECT_EQ(s.next_step(), "monitor");
  s.finished = true;
  EXPECT_EQ(s.next_step(), "finished");
}

TEST_F(WizardStateTest, NoStateInAFreshCaptureOrAMissingFile) {
  EXPECT_EQ(read_wizard_state(file_), std::nullopt);
  make_capture({});
  EXPECT_EQ(read_wizard_state(file_), std::nullopt);
}

TEST_F(WizardStateTest, RoundTripsAndKeepsTheCaptureValid) {
  make_capture({{capture::RunKind::kSweep, true}});
  WizardState s;
  s.control = "iTNC530 (NC 340490 06 SP3)";
  s.host = "192.168.0.5";
  s.port = 19001;
  s.axes = {"X"};
  s.progress["X"].sweep_run = "sweep_X_1";
  s.profile_file = "cap.json";
  s.report_directory = "cap-report";
  write_wizard_state(file_, s);
  auto back = read_wizard_state(file_);
  ASSERT_TRUE(back);
  EXPECT_FALSE(back->updated_utc.empty());
  s.updated_utc = back->updated_utc;
  EXPECT_EQ(*back, s);
  EXPECT_EQ(back->next_step(), "impulse X");
  // Replaced, not appended.
  s.progress["X"].impulse_run = "impulse_X_2";
  s.fit_accepted = true;
  write_wizard_state(file_, s);
  back = read_wizard_state(file_);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->progress.at("X").impulse_run, "impulse_X_2");
  EXPECT_TRUE(back->fit_accepted);
  // The capture stays a valid capture, and new runs can be added after the state.
  EXPECT_EQ(capture::read_capture(file_).runs.size(), 1u);
  {
    auto writer = capture::CaptureWriter::open(file_);
    EXPECT_TRUE(writer.recovery_notes().empty());
  }
  EXPECT_TRUE(read_wizard_state(file_));
}

TEST_F(WizardStateTest, RefusesAnUnknownStateVersion) {
  make_capture({});
  write_wizard_state(file_, WizardState{});
  // Damage the version as a later drivecal might write it.
  { auto writer = capture::CaptureWriter::open(file_); }
  const hid_t f = H5Fopen(file_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t g = H5Gopen2(f, "wizard", H5P_DEFAULT);
  const hid_t space = H5Screate(H5S_SCALAR);
  H5Adelete(g, "format_version");
  const hid_t a = H5Acreate2(g, "format_version", H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT);
  const long long v = 7;
  H5Awrite(a, H5T_NATIVE_LLONG, &v);
  H5Aclose(a);
  H5Sclose(space);
  H5Gclose(g);
  H5Fclose(f);
  try {
    read_wizard_state(file_);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("format_version 7 unknown"), std::string::npos);
  }
}

TEST_F(WizardStateTest, ReconcileForgetsMissingRunsAndOffersInterruptedStepsAgain) {
  make_capture({{capture::RunKind::kSweep, true}, {capture::RunKind::kImpulse, false}});
  const auto capture = capture::read_capture(file_);
  WizardState s;
  s.axes = {"X", "Q"};
  s.progress["X"].sweep_run = "sweep_X_1";
  s.progress["Q"].sweep_run = "sweep_Q_1";
  auto notes = reconcile_state(s, capture);
  EXPECT_EQ(s.axes, std::vector<std::string>{"X"});  // Q has no datasheet
  EXPECT_EQ(s.next_step(), "impulse X");
  std::string all;
  for (const auto& n : notes) all += n + "\n";
  EXPECT_NE(all.find("axis Q has no datasheet"), std::string::npos) << all;
  EXPECT_NE(all.find("sweep of X: done (run 'sweep_X_1')"), std::string::npos) << all;
  EXPECT_NE(all.find("'impulse_X_2' was interrupted (interrupted by the user)"), std::string::npos)
      << all;
  // An accepted run that is gone is recorded again, and the fit after it is redone.
  s.progress["X"].sweep_run = "sweep_X_9";
  s.progress["X"].impulse_run = "impulse_X_2";
  s.fit_accepted = s.exported = s.finished = true;
  notes = reconcile_state(s, capture);
  EXPECT_EQ(s.next_step(), "sweep X");
  EXPECT_FALSE(s.fit_accepted);
}

TEST(WizardCommandLine, MonitorCommandIsShellQuoted) {
  EXPECT_EQ(monitor_command("m.json", "pocket.h5", "", 19000),
            "drivecal-monitor --profile m.json --process pocket.h5");
  EXPECT_EQ(monitor_command("my profile.json", "p.h5", "192.168.0.5", 19001),
            "drivecal-monitor --profile 'my profile.json' --process p.h5 --host 192.168.0.5 "
            "--port 19001");
  EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
}

// The wizard on a scripted terminal, without a control.
TEST_F(WizardStateTest, UnreachableControlIsReportedWithAdvice) {
  WizardOptions options;
  options.capture_file = file_.string();
  options.target.host = "127.0.0.1";
  options.target.port = 1;  // nothing listens there
  options.target.timeout_s = 1.0;
  std::istringstream in("\nno\n");
  std::ostringstream out;
  StreamTerminal terminal(in, out);
  EXPECT_EQ(run_wizard(options, terminal), kWizardControlError);
  EXPECT_NE(out.str().find("Cannot reach the control"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("LSV-2 (DNC) interface"), std::string::npos);
  EXPECT_FALSE(fs::exists(file_));  // nothing created
}

TEST_F(WizardStateTest, UnansweredPromptInNonInteractiveModeNamesItsId) {
  WizardOptions options;
  options.capture_file = file_.string();
  std::ostringstream out;
  AnswersTerminal terminal(Answers::parse("# empty\n", "answers.txt"), false, out);
  EXPECT_EQ(run_wizard(options, terminal), kWizardInputError);
  EXPECT_NE(out.str().find("prompt 'connect.host'"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("answers.txt"), std::string::npos);
}

TEST_F(WizardStateTest, AFinishedCaptureOffersToRedoAStep) {
  make_capture({{capture::RunKind::kSweep, true}, {capture::RunKind::kImpulse, true}});
  WizardState s;
  s.axes = {"X"};
  s.progress["X"] = {"sweep_X_1", "impulse_X_2"};
  s.profile_file = (dir_ / "cap.json").string();
  s.fit_accepted = s.exported = s.finished = true;
  write_wizard_state(file_, s);
  WizardOptions options;
  options.capture_file = file_.string();
  std::ostringstream out;
  AnswersTerminal terminal(Answers::parse("resume.redo = nothing\n", "answers.txt"), false, out);
  EXPECT_EQ(run_wizard(options, terminal), kWizardFinished);
  EXPECT_NE(out.str().find("Resuming"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("This capture is commissioned"), std::string::npos);
  // Redo the sweep: the state forgets it; the wizard then wants the control (no answer: error).
  std::ostringstream out2;
  AnswersTerminal redo(Answers::parse("resume.redo = sweep-X\nsweep.X.start = quit\n", "a.txt"),
                       false, out2);
  EXPECT_EQ(run_wizard(options, redo), kWizardPaused);
  EXPECT_NE(out2.str().find("Move the X axis now?"), std::string::npos) << out2.str();
  const auto back = read_wizard_state(file_);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->next_step(), "sweep X");
}

TEST_F(WizardStateTest, AMissingProfileIsFittedAgainAndAFailedFitStopsWithoutAProfile) {
  make_capture({{capture::RunKind::kSweep, true}, {capture::RunKind::kImpulse, true}});
  WizardState s;
  s.axes = {"X"};
  s.progress["X"] = {"sweep_X_1", "impulse_X_2"};
  s.profile_file = (dir_ / "gone.json").string();
  s.fit_accepted = true;
  write_wizard_state(file_, s);
  WizardOptions options;
  options.capture_file = file_.string();
  std::ostringstream out;
  AnswersTerminal terminal(std::nullopt, true, out);
  // 100 rows of constant signals cannot be fitted: no profile, and the wizard stops there.
  EXPECT_EQ(run_wizard(options, terminal), kWizardPaused);
  EXPECT_NE(out.str().find("is gone: fitting again"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("No profile was written."), std::string::npos) << out.str();
  const auto back = read_wizard_state(file_);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->next_step(), "fit");
}

}  // namespace
}  // namespace drivecal::wizard
