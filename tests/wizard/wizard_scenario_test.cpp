// drivecal wizard end to end against a local virtual-tnc (issue 6 §1): non-interactive with an
// answers file, interrupted by Ctrl-C and resumed, and interactive in a real terminal (tmux).
// Axis X only (the three axes take three times as long and add nothing the wizard does
// differently); the local virtual-tnc runs with the speed-ups of tests/scenarios.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "drivecal/capture/capture_reader.hpp"
#include "drivecal/profile/profile_io.hpp"
#include "drivecal/wizard/wizard_state.hpp"
#include "process.hpp"

namespace drivecal::wizard {
namespace {
namespace fs = std::filesystem;
using scenario::Process;

const std::vector<std::string> kEnvironment = {std::string("DRIVECAL_VIRTUAL_TNC=") +
                                               VIRTUAL_TNC_EXECUTABLE};

// The speed-ups of tests/scenarios/refit_scenario_test.cpp.
const std::vector<std::string> kSpeedUps = {"--axes",
                                            "X",
                                            "--sweep-sim-speed",
                                            "20",
                                            "--sweep-interval-us",
                                            "600",
                                            "--impulse-sim-speed",
                                            "4",
                                            "--hits",
                                            "10"};

fs::path make_dir(const std::string& name) {
  const fs::path dir = fs::path(DRIVECAL_BINARY_DIR) / "wizard-scenarios" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto k = text.find(what); k != std::string::npos; k = text.find(what, k + 1)) ++n;
  return n;
}

void expect_profile_with_x(const fs::path& file) {
  ASSERT_TRUE(fs::exists(file)) << file;
  const profile::Profile p = profile::read_profile_file(file.string());
  ASSERT_EQ(p.axes.count("X"), 1u);
  EXPECT_DOUBLE_EQ(p.sample_rate_hz, 10000.0);
  // The identified inertia and the compensator are physical (virtual-tnc's X: J_e of the order of
  // 1e-3 kg·m², docs/virtual-tnc.md); the bandwidth is judged by the refit scenario.
  const auto& x = p.axes.at("X");
  EXPECT_GT(x.validation.bandwidth_hz, 50.0);
}

// Non-interactive: Ctrl-C during the impulse test, then the same command continues.
TEST(WizardScenario, AnswersFileRunIsInterruptedByCtrlCAndResumedToTheProfile) {
  const fs::path dir = make_dir("answers");
  const fs::path capture = dir / "m.h5";
  const fs::path answers = dir / "answers.txt";
  std::ofstream(answers) << "# the wizard's prompts for a local virtual-tnc, axis X\n"
                            "connect.host = local\n"
                            "identify.axes = X\n"
                            "identify.machine = \"virtual mill, hall 0\"\n"
                            "fit.load_torque.X = none\n"
                            "export.spindle_kt = 0.3\n"
                            "export.spindle_inertia = 0.012\n"
                            "monitor.process = part.h5\n";
  std::vector<std::string> argv = {DRIVECAL_EXECUTABLE, "wizard",         capture.string(),
                                   "--answers",         answers.string(), "--yes"};
  argv.insert(argv.end(), kSpeedUps.begin(), kSpeedUps.end());
  {
    Process first(argv, kEnvironment, dir);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(400);
    while (first.out().find("hit seen at") == std::string::npos &&
           std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    const std::string so_far = first.out();
    ASSERT_NE(so_far.find("hit seen at"), std::string::npos) << so_far << first.err();
    first.signal(SIGINT);
    EXPECT_EQ(first.wait(120), 3) << first.out() << first.err();
    const std::string out = first.out();
    EXPECT_NE(out.find("No control address given: starting a local virtual-tnc"), std::string::npos)
        << out;
    EXPECT_NE(out.find("== Sweep of X =="), std::string::npos);
    EXPECT_NE(out.find("The X axis will move over its travel: keep clear."), std::string::npos);
    EXPECT_NE(out.find("plateau  dir  planned rad/s"), std::string::npos);  // the live table
    // Every planned plateau was reported live, the last as "N/N".
    std::smatch last;
    EXPECT_TRUE(std::regex_search(out, last, std::regex(R"(\n +(\d+)/\1 +[+-] )"))) << out;
    EXPECT_NE(out.find("Sweep of X accepted: run 'sweep_X_1'"), std::string::npos);
    EXPECT_NE(out.find("Interrupted."), std::string::npos);
    EXPECT_NE(out.find("is kept in"), std::string::npos);
    EXPECT_EQ(out.find("\033["), std::string::npos);  // plain output when piped
  }
  {
    const auto state = read_wizard_state(capture);
    ASSERT_TRUE(state);
    EXPECT_EQ(state->next_step(), "impulse X");
    EXPECT_EQ(state->progress.at("X").sweep_run, "sweep_X_1");
    const auto c = capture::read_capture(capture);
    ASSERT_EQ(c.runs.size(), 2u);
    EXPECT_FALSE(c.runs[1].complete);  // the interrupted impulse run is kept
    EXPECT_GT(c.runs[1].samples, 0u);
    EXPECT_EQ(c.machine, "virtual mill, hall 0");
  }
  // The same command continues with the impulse test.
  Process second(argv, kEnvironment, dir);
  ASSERT_EQ(second.wait(600), 0) << second.out() << second.err();
  const std::string out = second.out();
  EXPECT_NE(out.find("Resuming"), std::string::npos) << out;
  EXPECT_NE(out.find("sweep of X: done (run 'sweep_X_1')"), std::string::npos) << out;
  EXPECT_NE(out.find("'impulse_X_1' was interrupted"), std::string::npos) << out;
  EXPECT_EQ(out.find("== Sweep of X =="), std::string::npos);  // not recorded again
  // Hit by hit, each judged, with the running coherence.
  EXPECT_GE(count(out, "hit seen at"), 10u) << out;
  EXPECT_GE(count(out, ": accepted"), 5u) << out;
  EXPECT_NE(out.find("accepted so far; coherence"), std::string::npos) << out;
  EXPECT_EQ(out.find("live analysis:"), std::string::npos) << out;
  EXPECT_NE(out.find("Compensated bandwidth against the 250 Hz target"), std::string::npos);
  EXPECT_NE(out.find("Report plots"), std::string::npos);
  EXPECT_NE(out.find(".png"), std::string::npos);
  EXPECT_NE(out.find("Profile exported: " + (dir / "m.json").string()), std::string::npos);
  EXPECT_NE(
      out.find("drivecal-monitor --profile " + (dir / "m.json").string() + " --process part.h5"),
      std::string::npos)
      << out;
  expect_profile_with_x(dir / "m.json");
  // The spindle's datasheet values went into the profile's spindle section.
  const profile::Profile exported = profile::read_profile_file((dir / "m.json").string());
  ASSERT_TRUE(exported.spindle.has_value());
  EXPECT_DOUBLE_EQ(exported.spindle->torque_constant_Nm_per_A, 0.3);
  ASSERT_TRUE(exported.spindle->inertia_kgm2.has_value());
  EXPECT_DOUBLE_EQ(*exported.spindle->inertia_kgm2, 0.012);
  EXPECT_NE(out.find("spindle section added to"), std::string::npos) << out;
  // The interrupted run stays; the accepted one is the newest (a failed gate may have added one).
  const auto c = capture::read_capture(capture);
  ASSERT_GE(c.runs.size(), 3u);
  EXPECT_EQ(c.runs[1].name, "impulse_X_1");
  EXPECT_FALSE(c.runs[1].complete);
  EXPECT_TRUE(c.runs.back().complete);
  const auto state = read_wizard_state(capture);
  ASSERT_TRUE(state);
  EXPECT_TRUE(state->finished);
  EXPECT_EQ(state->progress.at("X").sweep_run, "sweep_X_1");
  EXPECT_EQ(state->progress.at("X").impulse_run, c.runs.back().name);
}

// The pid of the wizard's process, from its local virtual-tnc's log name
// (/tmp/virtual-tnc-<pid>.log, acquire::LocalVirtualTnc), and that process's children.
std::vector<pid_t> children_of_wizard(const std::string& out, pid_t& wizard) {
  std::vector<pid_t> pids;
  wizard = 0;
  const std::regex log_name(R"(virtual-tnc-(\d+)\.log)");
  std::string last;
  for (auto it = std::sregex_iterator(out.begin(), out.end(), log_name);
       it != std::sregex_iterator(); ++it) {
    last = (*it)[1];
  }
  if (last.empty()) return pids;
  wizard = static_cast<pid_t>(std::stol(last));
  std::ifstream in("/proc/" + last + "/task/" + last + "/children");
  for (long pid; in >> pid;) pids.push_back(static_cast<pid_t>(pid));
  return pids;
}

// SIGKILL during the impulse test: the capture keeps what was flushed, and the wizard continues.
TEST(WizardScenario, KilledWizardResumesFromTheRecoveredCaptureAndAddsAnAxisLater) {
  const fs::path dir = make_dir("killed");
  const fs::path capture = dir / "m.h5";
  // The contract's form, `drivecal wizard -o PROFILE.json --yes`: the capture goes beside the
  // profile (m.h5), which the third run below names as CAPTURE.
  std::vector<std::string> argv = {DRIVECAL_EXECUTABLE, "wizard", "-o", (dir / "m.json").string(),
                                   "--yes"};
  argv.insert(argv.end(), kSpeedUps.begin(), kSpeedUps.end());
  {
    Process first(argv, kEnvironment, dir);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(400);
    while (count(first.out(), "hit seen at") < 3 && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ASSERT_GE(count(first.out(), "hit seen at"), 3u) << first.out() << first.err();
    pid_t wizard = 0;
    const std::vector<pid_t> children = children_of_wizard(first.out(), wizard);
    first.signal(SIGKILL);
    EXPECT_EQ(first.wait(30), 128 + SIGKILL);
    // The local virtual-tnc it started would outlive it: stop it by its id.
    for (const pid_t child : children) ::kill(child, SIGTERM);
  }
  Process second(argv, kEnvironment, dir);
  ASSERT_EQ(second.wait(600), 0) << second.out() << second.err();
  const std::string out = second.out();
  EXPECT_NE(out.find("sweep of X: done (run 'sweep_X_1')"), std::string::npos) << out;
  EXPECT_NE(out.find("'impulse_X_1' was interrupted"), std::string::npos) << out;
  expect_profile_with_x(dir / "m.json");
  const auto c = capture::read_capture(capture);
  ASSERT_GE(c.runs.size(), 3u);
  EXPECT_EQ(c.runs[1].name, "impulse_X_1");
  EXPECT_FALSE(c.runs[1].complete);  // recovered: marked incomplete, its flushed rows kept
  EXPECT_GT(c.runs[1].samples, 10000u);
  EXPECT_TRUE(c.runs[1].finished);

  // Run again naming another axis: it is added, and the profile then holds both.
  std::vector<std::string> more = {DRIVECAL_EXECUTABLE, "wizard", capture.string(), "--yes"};
  more.insert(more.end(), kSpeedUps.begin(), kSpeedUps.end());
  more[5] = "X,Y";  // --axes
  ASSERT_EQ(more[4], "--axes");
  Process third(more, kEnvironment, dir);
  ASSERT_EQ(third.wait(600), 0) << third.out() << third.err();
  EXPECT_NE(third.out().find("Adding axis Y to this capture"), std::string::npos) << third.out();
  EXPECT_EQ(third.out().find("== Sweep of X =="), std::string::npos);
  EXPECT_NE(third.out().find("== Sweep of Y =="), std::string::npos);
  const profile::Profile both = profile::read_profile_file((dir / "m.json").string());
  EXPECT_EQ(both.axes.size(), 2u);
  EXPECT_EQ(both.axes.count("Y"), 1u);
}

TEST(WizardScenario, BadAnswersFileIsRefusedNamingTheLine) {
  const fs::path dir = make_dir("bad-answers");
  std::ofstream(dir / "a.txt") << "connect.host = local\nidentify.axes X\n";
  std::string out;
  EXPECT_EQ(scenario::run({DRIVECAL_EXECUTABLE, "wizard", (dir / "m.h5").string(), "--answers",
                           (dir / "a.txt").string()},
                          kEnvironment, dir, 30, &out),
            1);
  EXPECT_NE(out.find("a.txt:2"), std::string::npos) << out;
  EXPECT_NE(out.find("no '='"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "m.h5"));
}

// ---- the interactive wizard in a real terminal ----------------------------------------------

class Tmux {
 public:
  explicit Tmux(const std::string& command)
      : socket_("drivecal-wizard-" + std::to_string(::getpid())) {
    run("new-session -d -x 200 -y 50 -s wizard " + quote(command));
  }
  ~Tmux() { run("kill-server"); }
  // The whole pane with its history; with escapes when `escapes`.
  std::string screen(bool escapes = false) const {
    return output(std::string("capture-pane -p -J -S -5000 -t wizard") + (escapes ? " -e" : ""));
  }
  void keys(const std::string& keys) const { run("send-keys -t wizard " + keys); }
  void type(const std::string& text) const { run("send-keys -t wizard -l " + quote(text)); }
  // Waits until the pane shows `text` at least `n` times; false after the timeout.
  bool wait_for(const std::string& text, double timeout_s, std::size_t n = 1) const {
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
    while (std::chrono::steady_clock::now() < deadline) {
      if (count(screen(), text) >= n) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return false;
  }

 private:
  static std::string quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  }
  std::string base() const { return std::string(TMUX_EXECUTABLE) + " -L " + socket_ + " "; }
  void run(const std::string& args) const {
    const int status = std::system((base() + args + " >/dev/null 2>&1").c_str());
    (void)status;
  }
  std::string output(const std::string& args) const {
    std::string text;
    if (FILE* p = ::popen((base() + args + " 2>/dev/null").c_str(), "r")) {
      char buffer[4096];
      std::size_t n;
      while ((n = std::fread(buffer, 1, sizeof buffer, p)) > 0) text.append(buffer, n);
      ::pclose(p);
    }
    return text;
  }
  std::string socket_;
};

TEST(WizardScenario, InteractiveWizardInATerminalCommissionsX) {
  if (std::string(TMUX_EXECUTABLE).empty() || !fs::exists(TMUX_EXECUTABLE)) {
    GTEST_SKIP() << "tmux not installed";
  }
  const fs::path dir = make_dir("tmux");
  std::string command =
      "cd " + dir.string() +
      " && LANG=C.UTF-8 TERM=xterm-256color DRIVECAL_VIRTUAL_TNC=" + VIRTUAL_TNC_EXECUTABLE + " " +
      DRIVECAL_EXECUTABLE + " wizard m.h5";
  for (const auto& a : kSpeedUps) command += " " + a;
  command += "; echo WIZARD-EXIT=$?; sleep 600";
  Tmux tmux(command);
  const auto step = [&](const std::string& text, double timeout_s, std::size_t n = 1) {
    const bool seen = tmux.wait_for(text, timeout_s, n);
    EXPECT_TRUE(seen) << "waiting for '" << text << "':\n" << tmux.screen();
    return seen;
  };
  ASSERT_TRUE(step("Address of the control ('local': a simulated machine here)", 30));
  EXPECT_NE(tmux.screen(true).find("\033[36m== Connect =="), std::string::npos)
      << "colours on a terminal";
  tmux.keys("Enter");
  ASSERT_TRUE(step("Axes to commission (comma-separated) (default X):", 60));
  EXPECT_NE(tmux.screen().find("starting a local virtual-tnc"), std::string::npos);
  EXPECT_NE(tmux.screen().find("Connected: "), std::string::npos) << tmux.screen();
  // Line editing (readline): "Z", to the start, "X", delete to the end -> "X".
  tmux.type("Z");
  tmux.keys("C-a");
  tmux.type("X");
  tmux.keys("C-k");
  tmux.keys("Enter");
  ASSERT_TRUE(step("Name of the machine (kept in the capture)", 30));
  EXPECT_EQ(tmux.screen().find("the control has no axis"), std::string::npos) << tmux.screen();
  tmux.keys("Enter");
  ASSERT_TRUE(step("Axis X: motor torque constant K_t", 30));
  EXPECT_NE(tmux.screen().find("[control] (default "), std::string::npos) << tmux.screen();
  tmux.keys("Enter");
  ASSERT_TRUE(step("Axis X: ball-screw lead, mm", 30));
  tmux.keys("Enter");
  ASSERT_TRUE(step("Axis X: drive efficiency", 30));
  tmux.keys("Enter");
  ASSERT_TRUE(step("Move the X axis now? [yes/skip/quit] (default yes):", 30));
  EXPECT_NE(tmux.screen().find("The X axis will move over its travel: keep clear."),
            std::string::npos);
  tmux.type("y");
  tmux.keys("Enter");
  ASSERT_TRUE(step("plateau  dir  planned rad/s", 300));
  ASSERT_TRUE(step("Accept this sweep, or record it again?", 400));
  EXPECT_NE(tmux.screen().find("ok  "), std::string::npos) << tmux.screen();
  tmux.type("accept");
  tmux.keys("Enter");
  ASSERT_TRUE(step("Move the X axis now? [yes/skip/quit] (default yes):", 30, 2));
  tmux.keys("Enter");
  ASSERT_TRUE(step("hit seen at", 120));
  ASSERT_TRUE(step("accepted so far", 300));
  ASSERT_TRUE(step("Accept this impulse test, or record it again?", 400));
  EXPECT_NE(tmux.screen().find(": accepted"), std::string::npos) << tmux.screen();
  tmux.type("a");  // a prefix is enough
  tmux.keys("Enter");
  ASSERT_TRUE(step("Profile to write (default m.json):", 30));
  tmux.keys("Enter");
  ASSERT_TRUE(step("Directory for the report plots (default m-report):", 30));
  tmux.keys("Enter");
  ASSERT_TRUE(step("Axis X: constant load torque in N·m", 30));
  tmux.type("heavy");  // not an answer: said why, and asked again
  tmux.keys("Enter");
  ASSERT_TRUE(step("is not auto, none or a torque in N·m", 30));
  tmux.keys("Enter");  // auto
  ASSERT_TRUE(step("Compensated bandwidth against the 250 Hz target", 600));
  ASSERT_TRUE(step("Accept the fit", 60));
  tmux.keys("Enter");
  ASSERT_TRUE(step("Spindle motor torque constant K_t,s in N·m/A", 60));
  tmux.keys("Enter");  // none: the profile gets no spindle section
  ASSERT_TRUE(step("Export the profile to (default m.json):", 60));
  tmux.keys("Enter");
  ASSERT_TRUE(step("Process file of the part to monitor (default pocket.h5):", 60));
  tmux.keys("Enter");
  ASSERT_TRUE(step("WIZARD-EXIT=", 60));
  const std::string screen = tmux.screen();
  EXPECT_NE(screen.find("WIZARD-EXIT=0"), std::string::npos) << screen;
  EXPECT_NE(screen.find("drivecal-monitor --profile m.json --process pocket.h5"), std::string::npos)
      << screen;
  EXPECT_NE(screen.find("Commissioning finished."), std::string::npos);
  expect_profile_with_x(dir / "m.json");
  const auto state = read_wizard_state(dir / "m.h5");
  ASSERT_TRUE(state);
  EXPECT_TRUE(state->finished);
}

}  // namespace
}  // namespace drivecal::wizard
