// tests/util_test.cpp: util/suggest.h (edit distance, closest names) and util/cli_suggest.h on
// a real CLI11 app shaped like wingman's (commands, nested commands, options with values); the
// start timeout `wingman run` gives a formation without --start-timeout; util/text.h's lists.
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>

#include "cli_suggest.h"
#include "options.h"
#include "wingman/runtime/options.h"
#include "wingman/util/suggest.h"
#include "wingman/util/text.h"

namespace {

using wingman::util::abbreviated_list;
using wingman::util::closest;
using wingman::util::did_you_mean;
using wingman::util::edit_distance;
using wingman::cli::unknown_name;
using V = std::vector<std::string>;

TEST(Suggest, EditDistanceCountsInsertionsDeletionsSubstitutionsAndAdjacentSwaps) {
  EXPECT_EQ(edit_distance("", ""), 0u);
  EXPECT_EQ(edit_distance("sim", "sim"), 0u);
  EXPECT_EQ(edit_distance("", "sim"), 3u);
  EXPECT_EQ(edit_distance("sim", ""), 3u);
  EXPECT_EQ(edit_distance("simm", "sim"), 1u);       // insertion
  EXPECT_EQ(edit_distance("chek", "check"), 1u);     // deletion
  EXPECT_EQ(edit_distance("rander", "render"), 1u);  // substitution
  EXPECT_EQ(edit_distance("cehck", "check"), 1u);    // adjacent swap (Levenshtein: 2)
  EXPECT_EQ(edit_distance("--contoller", "--controller"), 1u);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("ca", "abc"), 3u);   // optimal string alignment, not 2
  EXPECT_EQ(edit_distance("Sim", "sim"), 1u);  // case counts
}

TEST(Suggest, ClosestNamesTheNearestWithinAThirdOfTheWordThenAbbreviations) {
  const V commands = {"topology", "check", "sim",     "compare", "design",
                      "run",      "plot",  "compose", "security"};
  EXPECT_EQ(closest("simm", commands), V{"sim"});
  EXPECT_EQ(closest("comprae", commands), V{"compare"});
  EXPECT_EQ(closest("compse", commands), V{"compose"});
  EXPECT_EQ(closest("xyz", commands), V{});             // 3 edits from everything
  EXPECT_EQ(closest("sim", commands), V{});             // the word itself is no suggestion
  EXPECT_EQ(closest("topo", commands), V{"topology"});  // an abbreviation
  EXPECT_EQ(closest("co", commands), V{});              // too short to abbreviate
  EXPECT_EQ(closest("rn", commands), V{"run"});         // 1 edit is always allowed
  // ties keep the candidates' order; the nearest come first; at most `max`
  EXPECT_EQ(closest("comprae", V{"compose", "compare"}), V{"compare"});  // 1 edit beats 2
  EXPECT_EQ(closest("abcdefghi", V{"abcdefgxx"}), V{"abcdefgxx"});       // 2 of 9 is close
  EXPECT_EQ(closest("cat", V{"bat", "cut", "car", "cart"}), (V{"bat", "cut", "car"}));  // max 3
  EXPECT_EQ(closest("cat", V{"bat", "cut"}, 1), V{"bat"});
  EXPECT_EQ(closest("", V{"a", "bb"}), V{"a"});
}

TEST(Suggest, DidYouMeanListsTheNames) {
  EXPECT_EQ(did_you_mean({}), "");
  EXPECT_EQ(did_you_mean({"sim"}), " (did you mean 'sim'?)");
  EXPECT_EQ(did_you_mean({"sim", "run"}), " (did you mean 'sim' or 'run'?)");
  EXPECT_EQ(did_you_mean({"a", "b", "c"}), " (did you mean 'a', 'b' or 'c'?)");
}

/// wingman's shape: commands at the top, `topology` with its own, options with values.
struct App {
  CLI::App app{"test"};
  std::string file, controller, out;
  int domain = 0;
  bool plots = false;
  App() {
    app.require_subcommand(1);
    auto* topo = app.add_subcommand("topology", "");
    topo->require_subcommand(1);
    topo->add_subcommand("check", "")->add_option("FILE", file)->required();
    topo->add_subcommand("render", "")->add_option("FILE", file)->required();
    auto* sim = app.add_subcommand("sim", "");
    sim->add_option("SCENARIO", file)->required();
    sim->add_option("--controller", controller);
    sim->add_option("-o,--out", out);
    sim->add_option("--domain", domain)->check(CLI::Range(0, 232));
    sim->add_flag("--plots", plots);
  }
  std::string why(const V& args) { return unknown_name(app, args, "wingman"); }
};

TEST(CliSuggest, AnUnknownCommandOrOptionIsNamedWithTheClosestKnownOnes) {
  App a;
  EXPECT_EQ(a.why({"simm", "x.yaml"}), "'simm' is not a command of wingman (did you mean 'sim'?)");
  EXPECT_EQ(a.why({"topology", "chek", "t.dot"}),
            "'chek' is not a command of wingman topology (did you mean 'check'?)");
  EXPECT_EQ(a.why({"fly"}), "'fly' is not a command of wingman (the commands: topology, sim)");
  EXPECT_EQ(a.why({"sim", "x.yaml", "--contoller", "fixed"}),
            "--contoller is not an option of wingman sim (did you mean '--controller'?)");
  EXPECT_EQ(a.why({"sim", "--contoller=fixed", "x.yaml"}),
            "--contoller is not an option of wingman sim (did you mean '--controller'?)");
  EXPECT_EQ(a.why({"sim", "x.yaml", "--zzzzzz"}),
            "--zzzzzz is not an option of wingman sim (wingman sim --help lists them)");
  EXPECT_EQ(a.why({"sim", "x.yaml", "--plot"}),
            "--plot is not an option of wingman sim (did you mean '--plots'?)");
}

TEST(CliSuggest, KnownNamesValuesAndWhatFollowsDoubleDashAreNotSuggestions) {
  App a;
  EXPECT_EQ(a.why({}), "");
  EXPECT_EQ(a.why({"sim", "x.yaml", "--controller", "fixed", "--plots", "-o", "out"}), "");
  // values that look like commands or are out of range are the option's, not unknown names
  EXPECT_EQ(a.why({"sim", "--out", "simm", "--domain", "300", "x.yaml"}), "");
  EXPECT_EQ(a.why({"sim", "x.yaml", "--", "--contoller"}), "");
  EXPECT_EQ(a.why({"sim", "x.yaml", "--help"}), "");
  EXPECT_EQ(a.why({"topology", "check", "chek"}), "");  // a file named chek
}

TEST(CliSuggest, AValueOutOfRangeNamesTheOptionAndTheRange) {
  App a;
  try {
    a.app.parse(V{"300", "--domain", "x.yaml", "sim"});  // CLI11 parses a reversed vector
    FAIL() << "--domain 300 was accepted";
  } catch (const CLI::ParseError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("--domain"), std::string::npos) << what;
    EXPECT_NE(what.find("300 not in range 0 to 232"), std::string::npos) << what;
  }
}

TEST(StartTimeout, GrowsWithTheFormationAboveOneHundredTwentyUavs) {
  using std::chrono::seconds;
  EXPECT_EQ(wingman::runtime::default_start_timeout(2), seconds(120));
  EXPECT_EQ(wingman::runtime::default_start_timeout(120), seconds(120));
  EXPECT_EQ(wingman::runtime::default_start_timeout(121), seconds(121));
  EXPECT_EQ(wingman::runtime::default_start_timeout(500), seconds(500));
  EXPECT_EQ(wingman::runtime::default_start_timeout(1000), seconds(1000));
}

TEST(StartTimeout, AGivenOneIsMarkedSoTheLauncherKeepsIt) {
  CLI::App app;
  wingman::runtime::RunOptions o;
  wingman::cli::add_timeout_options(app, o);
  app.parse(std::vector<std::string>{"30", "--start-timeout"});  // CLI11 parses a reversed vector
  EXPECT_TRUE(o.start_timeout_given);
  EXPECT_EQ(o.start_timeout, std::chrono::seconds(30));
  wingman::runtime::RunOptions d;
  CLI::App none;
  wingman::cli::add_timeout_options(none, d);
  none.parse(std::vector<std::string>{});
  EXPECT_FALSE(d.start_timeout_given);
}

}  // namespace

// A list of names in a message: whole up to `most`, then its head, "..." and its last name, so a
// 500-UAV formation's "waiting for" is a line.
TEST(Text, AbbreviatedListKeepsShortListsWholeAndLongOnesToTheirEnds) {
  EXPECT_EQ(abbreviated_list({}), "");
  EXPECT_EQ(abbreviated_list({"lead"}), "lead");
  EXPECT_EQ(abbreviated_list({"a", "b", "c"}, 3), "a, b, c");
  EXPECT_EQ(abbreviated_list({"a", "b", "c", "d"}, 3), "a, b, ..., d");
  V ids;
  for (int i = 92; i <= 184; ++i) ids.push_back("uav" + std::to_string(i));
  EXPECT_EQ(abbreviated_list(ids), "uav92, uav93, uav94, uav95, uav96, uav97, uav98, ..., uav184");
  EXPECT_EQ(abbreviated_list({"a", "b", "c"}, 0), "a, ..., c");  // below 2 counts as 2
}
