// End to end: virtual-tnc started with --job cuts a slot uploaded over LSV-2, and the
// dynamometer channel streamed over LSV-2 shows the cutting force.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "drivecal/lsv2/lsv2.hpp"
#include "raw_client.hpp"
#include "virtual_tnc_process.hpp"

namespace drivecal::tncserver {
namespace {

using lsv2::Bytes;
using testing::RawClient;

Bytes selector16(std::uint16_t v) {
  return {static_cast<std::uint8_t>(v >> 8), static_cast<std::uint8_t>(v)};
}
Bytes login(lsv2::Access a) { return lsv2::encode(lsv2::LoginRequest::of(a)); }
void expect_ok(RawClient& c, lsv2::Code code, const Bytes& payload = {}) {
  const lsv2::Telegram t = c.request(code, payload);
  ASSERT_EQ(t.code, lsv2::kT_OK) << code.to_string() << " -> " << t.code.to_string();
}

std::filesystem::path write_job() {
  const auto dir = std::filesystem::path(DRIVECAL_BINARY_DIR) / "tests" / "tncserver";
  std::filesystem::create_directories(dir);
  const nlohmann::json tools = {{"format", "drivecal-tools"},
                                {"version", 1},
                                {"tools",
                                 {{{"id", 1},
                                   {"type", "flat"},
                                   {"diameter_mm", 20},
                                   {"flutes", 2},
                                   {"helix_deg", 30},
                                   {"flute_length_mm", 30}}}}};
  std::ofstream(dir / "cutting_tools.json") << tools.dump(2);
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
                              {"tools_file", "cutting_tools.json"}};
  std::ofstream(dir / "cutting_job.json") << job.dump(2);
  return dir / "cutting_job.json";
}

TEST(VirtualTncCutting, StreamsTheDynamometerOfASlotOverLsv2) {
  if (!::drivecal::testing::built_virtual_tnc()) GTEST_SKIP() << "virtual-tnc was not built";
  ::drivecal::testing::VirtualTncOptions o;
  o.extra_args = {"--job", write_job().string(), "--realtime-factor", "2"};
  ::drivecal::testing::VirtualTncProcess tnc(o);
  EXPECT_NE(tnc.operator_command("job").find("material=Al7075-T6"), std::string::npos);

  RawClient c(tnc.host(), tnc.lsv2_port());
  expect_ok(c, lsv2::kA_LG, login(lsv2::Access::kInspect));
  expect_ok(c, lsv2::kC_CC, selector16(7));
  expect_ok(c, lsv2::kC_CC, selector16(19));
  expect_ok(c, lsv2::kA_LG, login(lsv2::Access::kFile));
  const std::string program =
      "%SLOT G71 *\nN10 G90 G17 *\nN20 T1 M6 *\nN30 S1000 M3 *\nN40 G00 X-12 Y0 Z5 *\n"
      "N50 G01 Z-4 F2000 *\nN60 G01 X22 F400 *\nN70 G00 Z5 *\nN80 M30 *\nN99999 %SLOT G71 *\n";
  expect_ok(
      c, lsv2::kC_FL,
      lsv2::encode(lsv2::FileTransferRequest{"TNC:\\nc_prog\\SLOT.I", lsv2::TransferMode::kText}));
  expect_ok(c, lsv2::kS_FL, lsv2::text_to_wire(program));
  expect_ok(c, lsv2::kT_FD);
  ASSERT_EQ(tnc.operator_command("select TNC:\\nc_prog\\SLOT.I").rfind("ok selected", 0), 0u);

  expect_ok(c, lsv2::kA_LG, login(lsv2::Access::kScope));
  const lsv2::ScopeSetup setup{
      100,
      {lsv2::ScopeSignal::axis(8, 0), lsv2::ScopeSignal::axis(8, 1), lsv2::ScopeSignal::axis(8, 2),
       lsv2::ScopeSignal::axis(0, 0), lsv2::ScopeSignal::plc(7, 7, 1000)}};
  const lsv2::Telegram op = c.request(lsv2::kR_OP, lsv2::encode(setup));
  ASSERT_EQ(op.code, lsv2::kS_OP);
  const auto details = lsv2::decode_signal_details(op.payload, 5);
  EXPECT_EQ(details[0].unit, "N");
  ASSERT_EQ(tnc.operator_command("start"), "ok started");

  lsv2::Telegram t = c.request(lsv2::kR_OD, lsv2::encode(lsv2::ScopeTrigger{}));
  double sum_fy = 0.0, sum_fx = 0.0, peak_fy = 0.0;
  long samples = 0;
  std::int32_t last_block = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (t.code == lsv2::kS_OD && last_block < 70 &&
         std::chrono::steady_clock::now() - t0 < std::chrono::seconds(30)) {
    const lsv2::ScopeData d = lsv2::decode_scope_data(t.payload, 5);
    for (std::size_t i = 0; i < d.signals[0].samples.size(); ++i) {
      const double x_mm = d.signals[3].samples[i] * details[3].factor;
      last_block = d.signals[4].samples[i];
      if (last_block == 60 && x_mm > 12.0) {  // full slot
        const double fx = d.signals[0].samples[i] * details[0].factor;
        const double fy = d.signals[1].samples[i] * details[1].factor;
        sum_fx += fx;
        sum_fy += fy;
        peak_fy = std::max(peak_fy, std::abs(fy));
        ++samples;
      }
    }
    t = c.request(lsv2::kT_OK);
  }
  expect_ok(c, lsv2::kT_BD);
  ASSERT_GT(samples, 5000) << "the slot was not streamed (last block " << last_block << ")";
  const double mean_fy = sum_fy / samples;
  // Slotting Al7075 4 × 20 mm at 0.2 mm/tooth, two flutes: |F̄_y| = N a (K_tc f_t / 4 + K_te/π)
  // ≈ 390 N with the nominal data; the machine's true coefficients are within ±15 %.
  EXPECT_GT(std::abs(mean_fy), 0.8 * 390.0);
  EXPECT_LT(std::abs(mean_fy), 1.25 * 390.0);
  EXPECT_GT(peak_fy, std::abs(mean_fy));
  EXPECT_TRUE(std::isfinite(sum_fx));
  EXPECT_NE(tnc.operator_command("job").find("failed=0"), std::string::npos);
}

}  // namespace
}  // namespace drivecal::tncserver
