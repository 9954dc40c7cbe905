#include "drivecal/wizard/answers.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "drivecal/core/error.hpp"

namespace drivecal::wizard {
namespace {

std::string error_of(const std::string& text) {
  try {
    Answers::parse(text, "a.txt");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Answers, ParsesIdsValuesCommentsAndQuotes) {
  Answers a = Answers::parse(
      "# comment\n\n  identify.axes = X,Y \nmonitor.process = \"my part #1.h5\"  # note\n"
      "fit.report =\nsweep.X.start=yes\r\n",
      "a.txt");
  EXPECT_EQ(a.size(), 4u);
  EXPECT_EQ(a.next("identify.axes"), "X,Y");
  EXPECT_EQ(a.next("monitor.process"), "my part #1.h5");
  EXPECT_EQ(a.next("fit.report"), "");
  EXPECT_EQ(a.next("sweep.X.start"), "yes");
  EXPECT_EQ(a.next("connect.host"), std::nullopt);
  EXPECT_EQ(a.line_of("monitor.process"), 4);
}

TEST(Answers, RepeatedIdsAnswerSuccessiveAskingsAndTheLastRepeats) {
  Answers a = Answers::parse("impulse.X.accept = redo\nimpulse.X.accept = accept\n", "a.txt");
  EXPECT_EQ(a.next("impulse.X.accept"), "redo");
  EXPECT_EQ(a.next("impulse.X.accept"), "accept");
  EXPECT_EQ(a.next("impulse.X.accept"), "accept");
}

TEST(Answers, UnescapesQuotedValues) {
  Answers a = Answers::parse(R"(x = "say \"hi\" \\ there")", "a.txt");
  EXPECT_EQ(a.next("x"), R"(say "hi" \ there)");
}

TEST(Answers, ReportsIdsNeverAsked) {
  Answers a = Answers::parse("a = 1\nb = 2\nc = 3\n", "a.txt");
  a.next("b");
  EXPECT_EQ(a.unused(), (std::vector<std::string>{"a", "c"}));
}

TEST(Answers, MalformedLinesNameTheLine) {
  EXPECT_NE(error_of("a = 1\nno equals sign\n").find("a.txt:2"), std::string::npos);
  EXPECT_NE(error_of("a = 1\nno equals sign\n").find("no '='"), std::string::npos);
  EXPECT_NE(error_of(" = value\n").find("a.txt:1"), std::string::npos);
  EXPECT_NE(error_of("\n\nbad id! = 3\n").find("a.txt:3"), std::string::npos);
  EXPECT_NE(error_of("\n\nbad id! = 3\n").find("'bad id!'"), std::string::npos);
  EXPECT_NE(error_of("x = \"open\n").find("'x'"), std::string::npos);
  EXPECT_NE(error_of("x = \"open\n").find("not closed"), std::string::npos);
  EXPECT_NE(error_of("x = \"a\" b\n").find("after the closing quote"), std::string::npos);
  EXPECT_NE(error_of("x = \"a\\n\"\n").find("backslash"), std::string::npos);
  EXPECT_NE(error_of(std::string("x = a\0b\n", 8)).find("NUL"), std::string::npos);
  EXPECT_NE(error_of(std::string(200, 'k') + " = 1").find("1-128"), std::string::npos);
}

TEST(Answers, RefusesHugeFilesAndMissingFiles) {
  EXPECT_THROW(Answers::parse(std::string(Answers::kMaxBytes + 1, '#'), "big"), InputError);
  EXPECT_THROW(Answers::read_file("/nonexistent/answers.txt"), IoError);
}

TEST(Answers, ReadsAFile) {
  const auto path = std::filesystem::temp_directory_path() / "drivecal_answers_test.txt";
  { std::ofstream(path) << "connect.host = local\n"; }
  Answers a = Answers::read_file(path.string());
  EXPECT_EQ(a.source(), path.string());
  EXPECT_EQ(a.next("connect.host"), "local");
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace drivecal::wizard
