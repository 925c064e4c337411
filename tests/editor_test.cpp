// The editable topology document (wingman topology edit's model): lossless round trips on every
// example, each edit's exact text, the checker's problems located on UAVs and edges, refusals.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "wingman/topology/dot_document.h"
#include "wingman/topology/formation.h"
#include "wingman/topology/generate.h"

namespace topo = wingman::topology;
using topo::DotDocument;
using topo::Role;

namespace {

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string example(const std::string& name) {
  return read(std::filesystem::path(WINGMAN_SOURCE_DIR) / "topology" / name);
}

/// The document's UAVs and edges agree with what the loader builds from the same text.
void expect_same_as_loader(const DotDocument& d) {
  const topo::Formation f = topo::parse_topology(d.text(), d.name());
  std::set<std::string> ours, theirs;
  for (const auto& n : d.nodes()) ours.insert(n.id);
  for (const auto& u : f.uavs()) theirs.insert(u.id);
  EXPECT_EQ(ours, theirs);
  EXPECT_EQ(d.nodes().size(), f.size());
  std::size_t in_edges = 0;
  for (const auto& u : f.uavs()) in_edges += (u.leader ? 1 : 0) + u.backups.size();
  EXPECT_EQ(d.edges().size(), in_edges);
  for (const auto& e : d.edges()) {
    const auto& to = f.uav(*f.find(e.to));
    ASSERT_TRUE(to.leader) << e.from << " -> " << e.to;
    EXPECT_EQ(e.nominal, f.uav(*to.leader).id == e.from) << e.from << " -> " << e.to;
  }
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

}  // namespace

TEST(DotDocument, EveryExampleRoundTripsByteIdenticalAndAgreesWithTheLoader) {
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(
           std::filesystem::path(WINGMAN_SOURCE_DIR) / "topology")) {
    if (entry.path().extension() != ".dot") continue;
    const std::string text = read(entry.path());
    DotDocument d(text, entry.path().string());
    EXPECT_EQ(d.text(), text) << entry.path();
    EXPECT_TRUE(d.check().empty()) << entry.path();
    expect_same_as_loader(d);
    ++files;
  }
  EXPECT_GE(files, 6u);
}

TEST(DotDocument, GeneratedShapesRoundTrip) {
  for (auto shape : {topo::Shape::kChain, topo::Shape::kStar, topo::Shape::kTree, topo::Shape::kV,
                     topo::Shape::kRandom}) {
    topo::GenerateOptions o;
    o.shape = shape;
    o.n = 12;
    const std::string text = topo::generate_dot(o);
    DotDocument d(text, "generated");
    EXPECT_EQ(d.text(), text);
    expect_same_as_loader(d);
  }
}

TEST(DotDocument, RenameChangesEveryMentionAndNothingElse) {
  const std::string text = example("backup9.dot");
  DotDocument d(text, "backup9.dot");
  d.rename_uav("left1", "port1");
  std::string want = text;
  for (std::size_t at; (at = want.find("left1 ->")) != std::string::npos;)
    want.replace(at, 5, "port1");
  EXPECT_EQ(d.text(), want);
  EXPECT_TRUE(contains(d.text(), "// left2 and right2 can fall back to the lead"));
  EXPECT_TRUE(d.check().empty());
  EXPECT_FALSE(d.has_node("left1"));
  EXPECT_TRUE(d.has_edge("port1", "slot"));
}

TEST(DotDocument, RenameFollowsTheLeadAttributeAndQuotes) {
  DotDocument d("digraph g {\n  lead = \"boss\";\n  \"boss\" -> w [color=red];\n}\n", "g");
  d.rename_uav("boss", "chief");
  EXPECT_EQ(d.text(), "digraph g {\n  lead = \"chief\";\n  \"chief\" -> w [color=red];\n}\n");
  EXPECT_TRUE(d.check().empty());
}

TEST(DotDocument, RemovingALinkSplitsAChainAndTheCheckerNamesTheCutUav) {
  DotDocument d(example("chain5.dot"), "chain5.dot");
  d.remove_edge("uav2", "uav3");
  EXPECT_EQ(d.text(),
            "// A 5-UAV chain (column): each UAV tracks the one in front of it.\n"
            "digraph chain5 {\n  rankdir=LR;\n  lead -> uav1 -> uav2;\n  uav3 -> uav4;\n}\n");
  const auto problems = d.check();
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_TRUE(contains(problems[0].problem.message, "2 UAVs have no leader (lead, uav3)"))
      << problems[0].problem.message;
  EXPECT_EQ(problems[0].uavs, (std::vector<std::string>{"lead", "uav3"}));
}

TEST(DotDocument, RemovingTheOnlyEdgeKeepsBothUavs) {
  DotDocument d(example("paper.dot"), "paper.dot");
  d.remove_edge("lead", "wing");
  EXPECT_TRUE(contains(d.text(), "digraph paper {\n  lead;\n  wing;\n}\n")) << d.text();
  EXPECT_EQ(d.nodes().size(), 2u);
  EXPECT_TRUE(d.edges().empty());
}

TEST(DotDocument, RemovingAStarMemberDropsItFromTheListAndKeepsTheUav) {
  DotDocument d(example("star10.dot"), "star10.dot");
  d.remove_edge("lead", "s5");
  EXPECT_TRUE(contains(d.text(), "  lead -> { s1 s2 s3 s4 s6 s7 s8 s9 };\n  s5;\n}\n")) << d.text();
  d.add_edge("s4", "s5");
  EXPECT_TRUE(d.check().empty());
  expect_same_as_loader(d);
}

TEST(DotDocument, RetargetKeepsTheEdgesAttributesAndComments) {
  DotDocument d(example("backup9.dot"), "backup9.dot");
  d.retarget_edge("left1", "sweep", "right1", "sweep");
  EXPECT_TRUE(contains(d.text(), "  right1 -> sweep [role=backup];\n  sweep -> sweep2"))
      << d.text();
  EXPECT_TRUE(contains(d.text(), "// the sweep UAV flies behind the slot"));
  EXPECT_TRUE(d.check().empty());
}

TEST(DotDocument, SetRoleEditsTheAttributeList) {
  DotDocument d(
      "digraph g {\n  a -> b;\n  a -> c [color=red];\n  b -> c [role=nominal, color=blue];\n}\n",
      "g");
  d.set_role("a", "c", Role::kBackup);
  EXPECT_TRUE(contains(d.text(), "a -> c [color=red, role=backup];")) << d.text();
  d.set_role("b", "c", Role::kUnmarked);
  EXPECT_TRUE(contains(d.text(), "b -> c [color=blue];")) << d.text();
  d.set_role("a", "b", Role::kNominal);
  EXPECT_TRUE(contains(d.text(), "a -> b [role=nominal];")) << d.text();
  d.set_role("a", "b", Role::kUnmarked);
  EXPECT_TRUE(contains(d.text(), "  a -> b;\n")) << d.text();
  EXPECT_TRUE(d.check().empty());
}

TEST(DotDocument, SetRoleSplitsAnEdgeOutOfAStatement) {
  DotDocument d(example("tree15.dot"), "tree15.dot");
  d.add_edge("b", "a1");
  d.set_role("b", "a1", Role::kBackup);
  EXPECT_TRUE(contains(d.text(), "  b -> a1 [role=backup];\n}")) << d.text();
  d.set_role("a", "a1", Role::kNominal);  // written as `a -> { a1 a2 }`
  EXPECT_TRUE(contains(d.text(), "  a -> { a2 };")) << d.text();
  EXPECT_TRUE(contains(d.text(), "  a -> a1 [role=nominal];\n}")) << d.text();
  EXPECT_TRUE(d.check().empty());
  expect_same_as_loader(d);
}

TEST(DotDocument, ACycleIsReportedOnItsEdgesWithTheCheckersMessage) {
  DotDocument d(example("chain5.dot"), "chain5.dot");
  d.retarget_edge("uav1", "uav2", "uav4", "uav2");  // uav2 -> uav3 -> uav4 -> uav2
  const auto problems = d.check();
  ASSERT_FALSE(problems.empty());
  EXPECT_TRUE(contains(problems[0].problem.message,
                       "nominal edges uav2 -> uav3 -> uav4 -> uav2 form a cycle"))
      << problems[0].problem.message;
  EXPECT_EQ(problems[0].edges.size(), 3u);
  // The message is the loader's own, word for word.
  try {
    topo::parse_topology(d.text(), "chain5.dot");
    FAIL() << "the loader accepted a cycle";
  } catch (const topo::TopologyError& e) {
    EXPECT_EQ(e.problems()[0].message, problems[0].problem.message);
  }
}

TEST(DotDocument, BuildsAChainIntoATree) {
  DotDocument d(example("chain5.dot"), "chain5.dot");
  d.retarget_edge("uav2", "uav3", "uav1", "uav3");
  d.retarget_edge("uav3", "uav4", "lead", "uav4");
  d.add_uav("uav5");
  d.add_edge("uav4", "uav5");
  d.add_edge("uav1", "uav5", Role::kBackup);
  EXPECT_TRUE(d.check().empty()) << d.text();
  expect_same_as_loader(d);
  EXPECT_TRUE(contains(d.text(), "  rankdir=LR;\n")) << d.text();
  EXPECT_TRUE(contains(d.text(), "  uav5;\n  uav4 -> uav5;\n  uav1 -> uav5 [role=backup];\n}\n"))
      << d.text();
}

TEST(DotDocument, RemovingAUavRemovesItsEdgesAndMentions) {
  DotDocument d(example("tree15.dot"), "tree15.dot");
  d.remove_uav("a");
  EXPECT_FALSE(d.has_node("a"));
  EXPECT_TRUE(d.has_node("a1"));
  EXPECT_TRUE(contains(d.text(), "  lead -> { b };\n")) << d.text();
  EXPECT_FALSE(contains(d.text(), "a ->")) << d.text();
  d.remove_uav("b2");
  EXPECT_FALSE(d.has_node("b2"));
  EXPECT_TRUE(d.has_node("b21"));
  const auto problems = d.check();
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_TRUE(contains(problems[0].problem.message, "have no leader"))
      << problems[0].problem.message;
}

TEST(DotDocument, BadEditsThrowAndChangeNothing) {
  const std::string text = example("v7.dot");
  DotDocument d(text, "v7.dot");
  EXPECT_THROW(d.rename_uav("nobody", "x"), topo::EditError);
  EXPECT_THROW(d.rename_uav("left1", "left2"), topo::EditError);
  EXPECT_THROW(d.rename_uav("left1", "9lives"), topo::EditError);
  EXPECT_THROW(d.rename_uav("left1", "node"), topo::EditError);
  EXPECT_THROW(d.add_uav("lead"), topo::EditError);
  EXPECT_THROW(d.add_edge("lead", "left1"), topo::EditError);
  EXPECT_THROW(d.add_edge("lead", "lead"), topo::EditError);
  EXPECT_THROW(d.add_edge("lead", "ghost"), topo::EditError);
  EXPECT_THROW(d.remove_edge("left1", "lead"), topo::EditError);
  EXPECT_THROW(d.retarget_edge("lead", "left1", "lead", "right1"), topo::EditError);
  EXPECT_THROW(d.remove_uav("ghost"), topo::EditError);
  EXPECT_EQ(d.text(), text);
}

TEST(DotDocument, RefusesTextTheLoaderWouldRefuseToRead) {
  EXPECT_THROW(DotDocument("digraph g { a -> b ", "g"), topo::TopologyError);
  EXPECT_THROW(DotDocument("graph g { a -- b }", "g"), topo::TopologyError);
  EXPECT_THROW(DotDocument("", "g"), topo::TopologyError);
}

TEST(DotDocument, OneLineGraphsGetStatementsInsideTheBraces) {
  DotDocument d("digraph g { a -> b }", "g");
  d.add_uav("c");
  d.add_edge("b", "c");
  EXPECT_EQ(d.text(), "digraph g { a -> b c; b -> c; }");
  EXPECT_TRUE(d.check().empty());
}

TEST(DotDocument, AnEdgeSplitOffAStatementKeepsItsAttributes) {
  DotDocument d("digraph g {\n  lead -> { a b } [color=red];\n  b -> c;\n}\n", "g");
  d.set_role("lead", "b", Role::kNominal);
  EXPECT_EQ(d.text(),
            "digraph g {\n  lead -> { a } [color=red];\n  b -> c;\n  lead -> b [color=red, "
            "role=nominal];\n}\n");
  d.retarget_edge("lead", "a", "b", "a");
  EXPECT_EQ(d.text(),
            "digraph g {\n  a;\n  b -> c;\n  lead -> b [color=red, role=nominal];\n  b -> a "
            "[color=red];\n}\n");
  EXPECT_TRUE(d.check().empty());
  expect_same_as_loader(d);
}

TEST(DotDocument, IdsThatNeedQuotesAreQuotedInWhatTheEditorWrites) {
  DotDocument d("digraph g {\n  \"lead one\" -> \"wing 2\";\n  x;\n}\n", "g");
  d.add_edge("wing 2", "x");
  EXPECT_TRUE(contains(d.text(), "  \"wing 2\" -> x;\n}")) << d.text();
  EXPECT_EQ(d.edges().size(), 2u);
  EXPECT_FALSE(d.check().empty());  // not valid UAV ids: the checker says so
}

// Seeded random edits on every example: each applied edit leaves text the document reads back to
// the same UAVs and edges, every comment line of the file in place, and, whenever the checker
// accepts the text, the same formation as the loader's.
TEST(DotDocument, RandomEditSequencesStayReadableKeepCommentsAndAgreeWithTheLoader) {
  std::uint64_t state = 12345;
  auto next = [&](std::size_t n) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<std::size_t>((state >> 33) % n);
  };
  std::size_t applied = 0, refused = 0, valid = 0;
  for (const auto& entry : std::filesystem::directory_iterator(
           std::filesystem::path(WINGMAN_SOURCE_DIR) / "topology")) {
    if (entry.path().extension() != ".dot") continue;
    const std::string text = read(entry.path());
    std::vector<std::string> comments;
    std::istringstream lines(text);
    for (std::string l; std::getline(lines, l);)
      if (l.rfind("//", 0) == 0) comments.push_back(l);
    DotDocument d(text, entry.path().string());
    for (int k = 0; k < 150; ++k) {
      const auto& nodes = d.nodes();
      const auto& edges = d.edges();
      const std::string a = nodes[next(nodes.size())].id, b = nodes[next(nodes.size())].id;
      const Role role = static_cast<Role>(next(3));
      try {
        switch (next(edges.empty() ? 3 : 7)) {
          case 0:
            d.add_uav("n" + std::to_string(k));
            break;
          case 1:
            d.add_edge(a, b, role);
            break;
          case 2:
            if (nodes.size() > 2)
              d.remove_uav(a);
            else
              d.rename_uav(a, "r" + std::to_string(k));
            break;
          case 3: {
            const auto e = edges[next(edges.size())];
            d.remove_edge(e.from, e.to);
            break;
          }
          case 4: {
            const auto e = edges[next(edges.size())];
            d.retarget_edge(e.from, e.to, next(2) ? a : e.from, next(2) ? e.to : b);
            break;
          }
          case 5: {
            const auto e = edges[next(edges.size())];
            d.set_role(e.from, e.to, role);
            break;
          }
          default:
            d.rename_uav(a, "r" + std::to_string(k));
            break;
        }
        ++applied;
      } catch (const topo::EditError& e) {
        ++refused;
        const std::string why = e.what();
        EXPECT_TRUE(contains(why, "exists already") || contains(why, "receive from itself"))
            << why;  // every other edit applies
      }
      const DotDocument again(d.text(), "again");
      ASSERT_EQ(again.nodes().size(), d.nodes().size()) << d.text();
      ASSERT_EQ(again.edges().size(), d.edges().size()) << d.text();
      for (const auto& c : comments)
        ASSERT_TRUE(contains(d.text(), c + "\n")) << c << "\n" << d.text();
      if (d.check().empty()) {
        ++valid;
        expect_same_as_loader(d);
      }
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
  EXPECT_GT(applied, 500u);
  EXPECT_GT(valid, 10u);
  std::cout << applied << " edits applied, " << refused << " refused, " << valid << " valid\n";
}
