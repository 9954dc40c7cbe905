#include "drivecal/capture/run_copy.hpp"

#include <gtest/gtest.h>

#include "drivecal/capture/capture_reader.hpp"
#include "drivecal/core/error.hpp"
#include "test_support.hpp"

namespace drivecal::capture {
namespace {

using testing::kAxisX;
using testing::TempDir;

Run impulse_run() {
  Run run;
  run.name = "impulse_X_1";
  run.kind = RunKind::kImpulse;
  run.axis = "X";
  run.sample_rate_hz = 1000.0;
  run.attributes["operator"] = std::string("test");
  run.attributes["hits"] = std::int64_t{3};
  run.attributes["kind"] = std::string("impulse");  // managed by the writer: not copied
  for (const char* name : {"time", "current", "velocity", "hammer_force"}) {
    auto& d = run.datasets[name];
    d.unit = std::string(name) == "time"       ? "s"
             : std::string(name) == "current"  ? "A"
             : std::string(name) == "velocity" ? "rad/s"
                                               : "N";
    for (int i = 0; i < 50; ++i) d.values.push_back(i * 0.001 + (d.unit == "s" ? 0.0 : 0.5));
  }
  run.samples = 50;
  return run;
}

TEST(RunCopy, WritesARunHeldInMemoryThatReadsBackEqual) {
  TempDir dir;
  const auto path = dir.file("copy.h5");
  const capture::Run original = impulse_run();
  {
    auto writer = CaptureWriter::create(path, "copy test", {{"X", kAxisX}});
    write_run(writer, original);
    write_run(writer, original, "impulse_X_2");
  }
  const Capture c = read_capture(path);
  ASSERT_EQ(c.runs.size(), 2u);
  for (const capture::Run& r : c.runs) {
    EXPECT_EQ(r.kind, RunKind::kImpulse);
    EXPECT_EQ(r.axis, "X");
    EXPECT_DOUBLE_EQ(r.sample_rate_hz, 1000.0);
    EXPECT_TRUE(r.complete);
    ASSERT_EQ(r.samples, 50u);
    for (const auto& [name, d] : original.datasets) {
      EXPECT_EQ(r.dataset(name).unit, d.unit) << name;
      EXPECT_EQ(r.dataset(name).values, d.values) << name;
    }
    EXPECT_EQ(std::get<std::string>(r.attributes.at("operator")), "test");
    EXPECT_EQ(std::get<std::int64_t>(r.attributes.at("hits")), 3);
  }
  EXPECT_EQ(c.runs[1].name, "impulse_X_2");
}

TEST(RunCopy, RefusesDatasetsOfUnequalLengthNamingTheDataset) {
  TempDir dir;
  capture::Run run = impulse_run();
  run.datasets["current"].values.pop_back();
  auto writer = CaptureWriter::create(dir.file("bad.h5"), "copy test", {{"X", kAxisX}});
  try {
    write_run(writer, run);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(e.where().find("current"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(writer.has_run("impulse_X_1"));
}

}  // namespace
}  // namespace drivecal::capture
