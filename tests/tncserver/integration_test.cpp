// Integration tests: the virtual-tnc executable on free ports, talked to with raw LSV-2.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <random>
#include <set>
#include <thread>

#include "drivecal/lsv2/lsv2.hpp"
#include "raw_client.hpp"
#include "virtual_tnc_process.hpp"

namespace drivecal::tncserver {
namespace {

using lsv2::Bytes;
using lsv2::StatusCode;
using lsv2::Telegram;
using testing::RawClient;
using Process = ::drivecal::testing::VirtualTncProcess;
using ProcessOptions = ::drivecal::testing::VirtualTncOptions;

constexpr std::uint8_t code_of(StatusCode c) { return static_cast<std::uint8_t>(c); }

Bytes selector16(std::uint16_t v) {
  return {static_cast<std::uint8_t>(v >> 8), static_cast<std::uint8_t>(v)};
}

Bytes login(lsv2::Access a) { return lsv2::encode(lsv2::LoginRequest::of(a)); }

std::unique_ptr<Process> start_tnc(std::vector<std::string> extra = {}) {
  if (!::drivecal::testing::built_virtual_tnc()) return nullptr;
  ProcessOptions o;
  o.extra_args = std::move(extra);
  return std::make_unique<Process>(o);
}

#define REQUIRE_TNC(p) \
  if (!(p)) GTEST_SKIP() << "virtual-tnc was not built"

void expect_ok(RawClient& c, lsv2::Code code, const Bytes& payload = {}) {
  const Telegram t = c.request(code, payload);
  EXPECT_EQ(t.code, lsv2::kT_OK) << code.to_string() << " -> " << t.code.to_string();
}

// What pyLSV2's connect() sends, checking each answer.
lsv2::SystemParameters connect_like_pylsv2(RawClient& c) {
  expect_ok(c, lsv2::kA_LG, login(lsv2::Access::kInspect));
  EXPECT_EQ(lsv2::decode_version_info(c.request(lsv2::kR_VR).payload).control, "iTNC530");
  EXPECT_EQ(c.request(lsv2::kR_VR, {5}).code, lsv2::kS_VR);
  EXPECT_EQ(c.request(lsv2::kR_VR, {7}).code, lsv2::kT_ER);
  const lsv2::SystemParameters p = lsv2::decode_system_parameters(c.request(lsv2::kR_PR).payload);
  for (std::uint8_t sel : {1, 2, 3}) {
    EXPECT_EQ(c.request(lsv2::kR_CI, {0, 0, 0, sel}).code, lsv2::kS_CI);
  }
  expect_ok(c, lsv2::kC_CC, selector16(7));
  expect_ok(c, lsv2::kC_CC, selector16(19));
  expect_ok(c, lsv2::kA_LG, login(lsv2::Access::kFile));
  return p;
}

class VirtualTncProcessTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { tnc_ = start_tnc().release(); }
  static void TearDownTestSuite() {
    delete tnc_;
    tnc_ = nullptr;
  }
  void SetUp() override { REQUIRE_TNC(tnc_); }
  static RawClient client() { return RawClient(tnc_->host(), tnc_->lsv2_port()); }
  static Process* tnc_;
};
Process* VirtualTncProcessTest::tnc_ = nullptr;

TEST_F(VirtualTncProcessTest, ListensOnLoopbackAndAnnouncesBothPortsInTheReadyLine) {
  EXPECT_EQ(tnc_->host(), "127.0.0.1");
  EXPECT_NE(tnc_->lsv2_port(), tnc_->operator_port());
  EXPECT_EQ(tnc_->ready_line().rfind("virtual-tnc ready lsv2=127.0.0.1:", 0), 0u);
}

TEST_F(VirtualTncProcessTest, ServesThePylsv2ConnectSequenceAndLogout) {
  RawClient c = client();
  const lsv2::SystemParameters p = connect_like_pylsv2(c);
  EXPECT_EQ(p.max_block_length, 4096);
  expect_ok(c, lsv2::kA_LO);
  EXPECT_EQ(c.request(lsv2::kR_VR).code, lsv2::kT_ER);  // logged out
}

TEST_F(VirtualTncProcessTest, AnswersMalformedAndUnknownTelegramsAndStaysUp) {
  {
    RawClient c = client();
    c.send_raw(Bytes{0, 0, 0, 1, 'x', 'x', 'x', 'x', 0});
    auto t = c.read();
    ASSERT_TRUE(t);
    EXPECT_EQ(t->payload, (Bytes{1, code_of(StatusCode::kUnknownTelegram)}));
    EXPECT_EQ(c.request(lsv2::Code{"Q_QQ"}).payload,
              (Bytes{1, code_of(StatusCode::kUnknownTelegram)}));
    EXPECT_EQ(c.request(lsv2::kA_LG, {'I', 'N', 'S'}).payload,
              (Bytes{1, code_of(StatusCode::kBadFormat)}));
    expect_ok(c, lsv2::kA_LG, login(lsv2::Access::kInspect));  // still the same connection
    // A header announcing 4 GiB: the server closes instead of waiting for it.
    c.send_raw(Bytes{0xFF, 0xFF, 0xFF, 0xF0, 'S', '_', 'F', 'L', 1, 2, 3});
    EXPECT_TRUE(c.closed_by_server(3.0));
  }
  {
    // Random garbage: answered or closed, never a hang or a crash.
    std::mt19937 rng(7);
    for (int round = 0; round < 5; ++round) {
      RawClient c = client();
      Bytes junk(3000);
      for (auto& b : junk) b = static_cast<std::uint8_t>(rng());
      c.send_raw(junk);
      (void)c.closed_by_server(0.5);
    }
  }
  RawClient c = client();
  connect_like_pylsv2(c);
  EXPECT_TRUE(tnc_->running());
}

TEST_F(VirtualTncProcessTest, SurvivesClientsVanishingMidStreamAndMidUpload) {
  for (int round = 0; round < 4; ++round) {
    RawClient c = client();
    expect_ok(c, lsv2::kA_LG, login(lsv2::Access::kScope));
    expect_ok(c, lsv2::kC_CC, selector16(7));
    ASSERT_EQ(
        c.request(lsv2::kR_OP,
                  lsv2::encode(lsv2::ScopeSetup{
                      100, {lsv2::ScopeSignal::axis(5, 0), lsv2::ScopeSignal::plc(7, 7, 1000)}}))
            .code,
        lsv2::kS_OP);
    ASSERT_EQ(c.request(lsv2::kR_OD, lsv2::encode(lsv2::ScopeTrigger{})).code, lsv2::kS_OD);
    c.send(lsv2::kT_OK);  // then vanish while the server is waiting for the block
    c.reset();
  }
  {
    RawClient c = client();
    connect_like_pylsv2(c);
    expect_ok(
        c, lsv2::kC_FL,
        lsv2::encode(lsv2::FileTransferRequest{"TNC:\\half.bin", lsv2::TransferMode::kBinary}));
    expect_ok(c, lsv2::kS_FL, Bytes(1000, 0x55));
    c.reset();
  }
  RawClient c = client();
  connect_like_pylsv2(c);
  EXPECT_EQ(c.request(lsv2::kR_FI, lsv2::encode_path("TNC:\\half.bin")).payload,
            (Bytes{1, code_of(StatusCode::kNoFile)}));
}

TEST_F(VirtualTncProcessTest, StreamsScopeWhileOtherClientsReadRunInfoAndWriteOverrides) {
  auto& op = *tnc_;
  ASSERT_EQ(op.operator_command("select TNC:\\nc_prog\\SWEEPX.I").rfind("ok selected", 0), 0u);
  ASSERT_EQ(op.operator_command("start"), "ok started");

  std::atomic<bool> scope_ok{false};
  std::atomic<int> blocks{0};
  std::atomic<long> last_block_word{-1};
  const double stream_s = 2.0;
  std::thread scope([&] {
    RawClient c = client();
    expect_ok(c, lsv2::kA_LG, login(lsv2::Access::kScope));
    expect_ok(c, lsv2::kC_CC, selector16(7));
    const auto setup =
        lsv2::ScopeSetup{100,
                         {lsv2::ScopeSignal::axis(5, 0), lsv2::ScopeSignal::axis(0, 0),
                          lsv2::ScopeSignal::plc(7, 7, 1000)}};
    if (c.request(lsv2::kR_OP, lsv2::encode(setup)).code != lsv2::kS_OP) return;
    Telegram t = c.request(lsv2::kR_OD, lsv2::encode(lsv2::ScopeTrigger{}));
    const auto t0 = std::chrono::steady_clock::now();
    std::uint32_t expected_seq = 0;
    bool contiguous = true;
    while (t.code == lsv2::kS_OD &&
           std::chrono::steady_clock::now() - t0 < std::chrono::duration<double>(stream_s)) {
      const lsv2::ScopeData d = lsv2::decode_scope_data(t.payload, 3);
      contiguous = contiguous && d.sequence == expected_seq++;
      last_block_word = d.signals[2].samples[31];
      ++blocks;
      t = c.request(lsv2::kT_OK);
    }
    expect_ok(c, lsv2::kT_BD);  // the client's stop
    scope_ok = contiguous && t.code == lsv2::kS_OD;
  });

  RawClient info = client();
  connect_like_pylsv2(info);
  expect_ok(info, lsv2::kA_LG, login(lsv2::Access::kDnc));
  RawClient pc = client();
  const lsv2::SystemParameters p = connect_like_pylsv2(pc);
  expect_ok(pc, lsv2::kA_LG, login(lsv2::Access::kPlcDebug));
  auto feed_override = [&] {
    return lsv2::decode_override_state(info.request(lsv2::kR_RI, selector16(25)).payload)
        .feed_centi_percent;
  };
  // 20 Hz override writes of 60 % for one second.
  std::uint16_t heartbeat = 0;
  bool seen = false;
  for (int i = 0; i < 20; ++i) {
    expect_ok(pc, lsv2::kC_MB,
              lsv2::encode(lsv2::make_override_write(p, {6000, 10000, 10000, ++heartbeat})));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    seen = seen || feed_override() == 6000;
  }
  EXPECT_TRUE(seen);
  EXPECT_EQ(feed_override(), 6000u);
  const auto stack = lsv2::decode_program_stack(info.request(lsv2::kR_RI, selector16(24)).payload);
  EXPECT_EQ(stack.main_program, "TNC:\\nc_prog\\SWEEPX.I");
  // No writes: the watchdog restores 100 % after 500 ms.
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  EXPECT_EQ(feed_override(), 10000u);

  scope.join();
  EXPECT_TRUE(scope_ok);
  // 100 us x 32 = 3.2 ms per block in real time.
  EXPECT_GT(blocks.load(), static_cast<int>(0.7 * stream_s / 0.0032));
  EXPECT_LT(blocks.load(), static_cast<int>(1.2 * stream_s / 0.0032) + 2);
  EXPECT_GT(last_block_word.load(), 0) << "the PLC channel carries the NC block number";
  op.operator_command("stop");
}

TEST_F(VirtualTncProcessTest, RunsAnIsoProgramUploadedOverLsv2) {
  RawClient c = client();
  connect_like_pylsv2(c);
  expect_ok(c, lsv2::kA_LG, login(lsv2::Access::kDnc));
  const std::string program =
      "%UPLOAD G71 *\nN10 G90 *\nN20 G01 X5 F6000 *\nN30 G01 X0 *\nN40 M30 *\n"
      "N99999 %UPLOAD G71 *\n";
  expect_ok(c, lsv2::kC_FL,
            lsv2::encode(
                lsv2::FileTransferRequest{"TNC:\\nc_prog\\UPLOAD.I", lsv2::TransferMode::kText}));
  expect_ok(c, lsv2::kS_FL, lsv2::text_to_wire(program));
  expect_ok(c, lsv2::kT_FD);  // secure file send: answered
  // A program left running by another test stops first (a controlled stop takes a moment).
  tnc_->operator_command("stop");
  for (int i = 0;
       i < 300 && tnc_->operator_command("status").find("state=running") != std::string::npos;
       ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(tnc_->operator_command("select TNC:\\nc_prog\\upload.i"),
            "ok selected TNC:\\nc_prog\\UPLOAD.I blocks=6");
  ASSERT_EQ(tnc_->operator_command("start"), "ok started");
  auto status = [&] {
    return lsv2::decode_program_status(c.request(lsv2::kR_RI, selector16(26)).payload);
  };
  std::set<std::uint32_t> blocks_seen;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (status() == lsv2::ProgramStatus::kStarted && std::chrono::steady_clock::now() < deadline) {
    blocks_seen.insert(
        lsv2::decode_program_stack(c.request(lsv2::kR_RI, selector16(24)).payload).line_number);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(status(), lsv2::ProgramStatus::kFinished);
  EXPECT_TRUE(blocks_seen.count(20) == 1 && blocks_seen.count(30) == 1);
  // The program ends when the interpolator does; the axis then settles into X0 within its
  // following error (seen: −0.0113 mm right at the end), so it is given a moment to arrive.
  double x_mm = 1e9;
  const auto settle_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  do {
    x_mm = lsv2::decode_axes_location(c.request(lsv2::kR_RI, selector16(22)).payload)
               .axes.at(0)
               .position;
    if (std::abs(x_mm) <= 0.01) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  } while (std::chrono::steady_clock::now() < settle_deadline);
  EXPECT_NEAR(x_mm, 0.0, 0.01);
  EXPECT_NE(tnc_->operator_command("status").find("state=finished"), std::string::npos);
}

TEST(VirtualTncProcessLimits, RefusesConnectionsBeyondTheLimitWithTooManyTcp) {
  auto tnc = start_tnc({"--max-connections", "2"});
  REQUIRE_TNC(tnc);
  auto a = std::make_unique<RawClient>(tnc->host(), tnc->lsv2_port());
  RawClient b(tnc->host(), tnc->lsv2_port());
  expect_ok(*a, lsv2::kA_LG, login(lsv2::Access::kInspect));
  expect_ok(b, lsv2::kA_LG, login(lsv2::Access::kInspect));
  {
    RawClient c(tnc->host(), tnc->lsv2_port());
    EXPECT_EQ(c.request(lsv2::kA_LG, login(lsv2::Access::kInspect)).payload,
              (Bytes{1, code_of(StatusCode::kTooManyOpenTcp)}));
    EXPECT_TRUE(c.closed_by_server(3.0));
  }
  a.reset();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  RawClient d(tnc->host(), tnc->lsv2_port());
  expect_ok(d, lsv2::kA_LG, login(lsv2::Access::kInspect));
}

TEST(VirtualTncProcessLimits, ExitsCleanlyOnSigterm) {
  auto tnc = start_tnc();
  REQUIRE_TNC(tnc);
  RawClient idle(tnc->host(), tnc->lsv2_port());
  expect_ok(idle, lsv2::kA_LG, login(lsv2::Access::kInspect));
  const int status = tnc->terminate();
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

// pyLSV2's own test suite against the executable (label "pylsv2"; needs DRIVECAL_PYLSV2_DIR,
// a pyLSV2 source tree, and python3-pytest for /usr/bin/python3).
TEST(Pylsv2Suite, PassesEveryControlFacingTest) {
  const char* dir = std::getenv("DRIVECAL_PYLSV2_DIR");
  if (dir == nullptr) GTEST_SKIP() << "set DRIVECAL_PYLSV2_DIR to a pyLSV2 source tree";
  auto tnc = start_tnc();
  REQUIRE_TNC(tnc);
  const std::string command =
      std::string("cd '") + dir +
      "' && PYTHONDONTWRITEBYTECODE=1 /usr/bin/python3 -m pytest tests -q --address 127.0.0.1 "
      "--port " +
      std::to_string(tnc->lsv2_port()) +
      " --timeout 5 --ignore=tests/test_secure_connection.py -p no:cacheprovider"
      " --deselect tests/test_translation.py::test_translation > /dev/null 2>&1";
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
}

}  // namespace
}  // namespace drivecal::tncserver
