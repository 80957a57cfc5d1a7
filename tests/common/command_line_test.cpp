#include <gtest/gtest.h>

#include "avp/util/command_line.hpp"

namespace avp {
namespace {

CommandLine makeCli() {
  CommandLine cli("prog", "Does things.");
  cli.addOption("cars", "N", "number of cars", "4");
  cli.addOption("map", "FILE", "premises map");
  cli.addFlag("verbose", "say more");
  cli.addPositional("SCENARIO", "scenario file", false);
  return cli;
}

TEST(CommandLine, ParsesBothOptionSpellingsFlagsAndPositionals) {
  CommandLine cli = makeCli();
  const char* argv[] = {"prog", "--cars", "7", "--map=a.textproto", "--verbose", "s.textproto"};
  ASSERT_TRUE(cli.parse(6, argv).has_value());
  EXPECT_EQ(cli.integer("cars").value(), 7);
  EXPECT_EQ(cli.value("map").value(), "a.textproto");
  EXPECT_TRUE(cli.flag("verbose"));
  EXPECT_EQ(cli.positional("SCENARIO").value(), "s.textproto");
}

TEST(CommandLine, DefaultsApplyWhenAbsent) {
  CommandLine cli = makeCli();
  const char* argv[] = {"prog"};
  ASSERT_TRUE(cli.parse(1, argv).has_value());
  EXPECT_EQ(cli.integer("cars").value(), 4);
  EXPECT_FALSE(cli.value("map").has_value());
  EXPECT_FALSE(cli.flag("verbose"));
  EXPECT_FALSE(cli.number("map").has_value());
}

TEST(CommandLine, ErrorsNameTheProblem) {
  {
    CommandLine cli = makeCli();
    const char* argv[] = {"prog", "--carz", "3"};
    const auto r = cli.parse(3, argv);
    ASSERT_FALSE(r.has_value());
    EXPECT_NE(r.error().find("--carz"), std::string::npos);
  }
  {
    CommandLine cli = makeCli();
    const char* argv[] = {"prog", "--map"};
    const auto r = cli.parse(2, argv);
    ASSERT_FALSE(r.has_value());
    EXPECT_NE(r.error().find("needs a value"), std::string::npos);
  }
  {
    CommandLine cli = makeCli();
    const char* argv[] = {"prog", "-cars"};
    EXPECT_FALSE(cli.parse(2, argv).has_value());
  }
  {
    CommandLine cli = makeCli();
    const char* argv[] = {"prog", "--cars", "many"};
    ASSERT_TRUE(cli.parse(3, argv).has_value());
    const auto n = cli.integer("cars");
    ASSERT_FALSE(n.has_value());
    EXPECT_NE(n.error().find("'many'"), std::string::npos);
  }
  {
    CommandLine cli = makeCli();
    const char* argv[] = {"prog", "--cars", "nan"};
    ASSERT_TRUE(cli.parse(3, argv).has_value());
    EXPECT_FALSE(cli.number("cars").has_value());
  }
}

TEST(CommandLine, HelpListsOptionsWithDefaultsAndSkipsRequiredChecks) {
  CommandLine cli("prog", "Does things.");
  cli.addOption("cars", "N", "number of cars", "4");
  cli.addPositional("FILE", "input");
  const char* argv[] = {"prog", "--help"};
  ASSERT_TRUE(cli.parse(2, argv).has_value());
  EXPECT_TRUE(cli.helpRequested());
  const std::string help = cli.help();
  EXPECT_NE(help.find("usage: prog [options] FILE"), std::string::npos);
  EXPECT_NE(help.find("--cars N"), std::string::npos);
  EXPECT_NE(help.find("(default: 4)"), std::string::npos);

  CommandLine strict("prog", "Does things.");
  strict.addPositional("FILE", "input");
  const char* none[] = {"prog"};
  EXPECT_FALSE(strict.parse(1, none).has_value());
}

}  // namespace
}  // namespace avp
