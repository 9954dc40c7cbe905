#include "drivecal/wizard/terminal.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "drivecal/acquire/capture_job.hpp"
#include "drivecal/core/error.hpp"

namespace drivecal::wizard {
namespace {

TEST(Terminal, PromptTextShowsChoicesAndDefault) {
  EXPECT_EQ(prompt_text(Prompt{"a", "Go?", std::string("yes"), {"yes", "no"}}),
            "Go? [yes/no] (default yes): ");
  EXPECT_EQ(prompt_text(Prompt{"a", "Name", std::nullopt, {}}), "Name: ");
}

TEST(Terminal, StreamTerminalTakesDefaultsPrefixesAndAsksAgainAfterInvalidAnswers) {
  std::istringstream in("\nmaybe\nn\n  sk \nabc\n42\n");
  std::ostringstream out;
  StreamTerminal t(in, out);
  EXPECT_TRUE(confirm(t, "q1", "Go?", true));   // empty: default
  EXPECT_FALSE(confirm(t, "q2", "Go?", true));  // "maybe" is refused, then "n"
  EXPECT_NE(out.str().find("'maybe' is not one of yes, no"), std::string::npos);
  EXPECT_EQ(ask(t, Prompt{"q3", "Step", std::string("yes"), {"yes", "skip", "quit"}}), "skip");
  const auto number = [](const std::string& a) {
    return a.find_first_not_of("0123456789") == std::string::npos ? "" : "not a number";
  };
  EXPECT_EQ(ask(t, Prompt{"q4", "N", std::nullopt, {}}, number), "42");
  EXPECT_NE(out.str().find("not a number"), std::string::npos);
  EXPECT_THROW(ask(t, Prompt{"q5", "More", std::nullopt, {}}), InputError);  // end of input
}

TEST(Terminal, AmbiguousPrefixIsRefused) {
  std::istringstream in("re\nredo\n");
  std::ostringstream out;
  StreamTerminal t(in, out);
  EXPECT_EQ(ask(t, Prompt{"q", "?", std::string("accept"), {"accept", "redo", "record"}}), "redo");
  EXPECT_NE(out.str().find("could be redo or record"), std::string::npos);
}

TEST(Terminal, AnswersTerminalUsesTheFileThenDefaultsWithYes) {
  std::ostringstream out;
  AnswersTerminal t(Answers::parse("a = no\n", "ans.txt"), true, out);
  EXPECT_FALSE(confirm(t, "a", "A?", true));
  EXPECT_TRUE(confirm(t, "b", "B?", true));
  EXPECT_NE(out.str().find("A? [yes/no] (default yes): no   [a, ans.txt:1]"), std::string::npos);
  EXPECT_NE(out.str().find("[b, --yes]"), std::string::npos);
  // A prompt without a default cannot be answered by --yes: the error names its id.
  try {
    ask(t, Prompt{"datasheet.X.kt", "K_t", std::nullopt, {}});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("prompt 'datasheet.X.kt'"), std::string::npos);
  }
}

TEST(Terminal, AnswersTerminalFailsOnAnInvalidAnswerNamingThePrompt) {
  std::ostringstream out;
  AnswersTerminal t(Answers::parse("sweep.X.start = perhaps\n", "ans.txt"), false, out);
  try {
    ask(t, Prompt{"sweep.X.start", "Go?", std::string("yes"), {"yes", "skip", "quit"}});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("prompt 'sweep.X.start': 'perhaps' is not one of"),
              std::string::npos);
  }
  // Without --yes an absent answer is an error even where a default exists.
  EXPECT_THROW(confirm(t, "other", "?", true), InputError);
}

TEST(Terminal, CtrlCBeforeAPromptEndsTheWizardInsteadOfAsking) {
  std::istringstream in("yes\n");
  std::ostringstream out;
  StreamTerminal t(in, out);
  acquire::stop_request().store(true);
  EXPECT_THROW(confirm(t, "q", "Go?", true), InputError);
  acquire::stop_request().store(false);
  EXPECT_TRUE(confirm(t, "q", "Go?", false));  // the answer was not consumed
}

TEST(Terminal, StyleIsPlainWithoutColour) {
  EXPECT_EQ(Style{false}.bad("x"), "x");
  EXPECT_EQ(Style{true}.bad("x"), "\033[31mx\033[0m");
}

}  // namespace
}  // namespace drivecal::wizard
