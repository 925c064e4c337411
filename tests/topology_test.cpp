// Tests of the topology library: every rule accepted and rejected with its exact message,
// derived data on the examples, generated formations, hostile inputs and the bad-file corpus.
#include <gtest/gtest.h>

#include "test_support.h"

using wingman::testing::remove_if_passed;

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "wingman/topology/formation.h"
#include "wingman/topology/generate.h"

namespace fs = std::filesystem;
using namespace wingman::topology;

namespace {

const fs::path kSource = WINGMAN_SOURCE_DIR;

/// The problems `text` produces, as "t.dot:line: message" strings; empty when valid.
std::vector<std::string> problems_of(const std::string& text) {
  try {
    parse_topology(text, "t.dot");
  } catch (const TopologyError& e) {
    std::vector<std::string> out;
    for (const auto& p : e.problems()) out.push_back(p.to_string());
    EXPECT_FALSE(out.empty()) << "TopologyError without problems";
    return out;
  }
  return {};
}

using wingman::testing::read;

std::vector<std::string> ids(const Formation& f, const std::vector<UavIndex>& v) {
  std::vector<std::string> out;
  for (auto i : v) out.push_back(f.uav(i).id);
  return out;
}

using Lines = std::vector<std::string>;

}  // namespace

// ---- accepted ------------------------------------------------------------------------------

TEST(TopologyAccepts, PaperPair) {
  Formation f = parse_topology("digraph paper { lead -> wing; }", "p.dot");
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f.uav(f.lead()).id, "lead");
  const UavIndex wing = *f.find("wing");
  EXPECT_EQ(f.uav(wing).leader, f.lead());
  EXPECT_EQ(f.uav(wing).depth, 1u);
  EXPECT_EQ(f.depth(), 1u);
  EXPECT_EQ(ids(f, f.topological_order()), (Lines{"lead", "wing"}));
}

TEST(TopologyAccepts, LoneLead) {
  Formation f = parse_topology("digraph solo { lead }", "s.dot");
  EXPECT_EQ(f.size(), 1u);
  EXPECT_EQ(f.depth(), 0u);
  EXPECT_EQ(f.uav(0).subtree_size, 1u);
}

TEST(TopologyAccepts, MarkedNominalAmongSeveral) {
  Formation f = parse_topology(
      "digraph g { a -> b; a -> c; b -> d [role=backup]; c -> d [role=nominal]; a -> d; }",
      "t.dot");
  const Uav& d = f.uav(*f.find("d"));
  EXPECT_EQ(f.uav(*d.leader).id, "c");
  EXPECT_EQ(ids(f, d.backups), (Lines{"b", "a"}));
  EXPECT_EQ(f.backup_count(), 2u);
}

TEST(TopologyAccepts, OneUnmarkedEdgeIsNominalWhenOthersAreBackup) {
  Formation f = parse_topology("digraph g { a -> b -> c; a -> c [role=backup]; }", "t.dot");
  const Uav& c = f.uav(*f.find("c"));
  EXPECT_EQ(f.uav(*c.leader).id, "b");
  EXPECT_EQ(ids(f, c.backups), (Lines{"a"}));
}

TEST(TopologyAccepts, DeclaredLeadAnonymousSubgraphsQuotesCommentsAndDrawingAttributes) {
  const std::string text = R"(// a comment
/* a block
   comment */
# a preprocessor-style line
digraph "formation one" {
  graph [rankdir=LR, label="test"];
  node [shape=box];
  edge [color=blue];
  lead = "L";
  "L" -> { a b } [penwidth=2];
  { rank=same; a; b }
  a:e -> c:w;
  subgraph cluster_x { label="x"; b -> d [role=nominal, style=bold]; }
  c -> d [role=backup];
}
)";
  Formation f = parse_topology(text, "t.dot");
  EXPECT_EQ(f.size(), 5u);
  EXPECT_EQ(f.uav(f.lead()).id, "L");
  EXPECT_EQ(f.uav(*f.uav(*f.find("d")).leader).id, "b");
  EXPECT_EQ(f.uav(*f.find("a")).line, 10u);
  EXPECT_EQ(f.uav(*f.find("c")).line, 12u);
}

TEST(TopologyAccepts, IdAtTheLengthLimit) {
  const std::string id(kMaxIdLength, 'x');
  Formation f = parse_topology("digraph g { lead -> " + id + " }", "t.dot");
  EXPECT_TRUE(f.find(id).has_value());
}

// ---- rejected, one rule at a time, with the exact message ----------------------------------

TEST(TopologyRejects, SelfLoop) {
  EXPECT_EQ(problems_of("digraph g {\n a -> b;\n b -> b;\n}"),
            (Lines{"t.dot:3: edge b -> b: a UAV cannot receive from itself (self-loop)"}));
}

TEST(TopologyRejects, DuplicateEdge) {
  EXPECT_EQ(problems_of("digraph g {\n a -> b;\n a -> b [role=backup];\n}"),
            (Lines{"t.dot:3: edge a -> b: duplicate edge (first at line 2)"}));
}

TEST(TopologyRejects, EdgeIntoDeclaredLead) {
  EXPECT_EQ(problems_of("digraph g {\n lead=a;\n a -> b;\n b -> a [role=backup];\n}"),
            (Lines{"t.dot:4: edge b -> a: edge into the lead 'a'; the lead receives from "
                   "nobody"}));
}

TEST(TopologyRejects, DeclaredLeadMissing) {
  EXPECT_EQ(problems_of("digraph g {\n lead=\"x\";\n a -> b;\n}"),
            (Lines{"t.dot:2: graph attribute lead=\"x\": no UAV with that id in this formation",
                   "t.dot:3: UAV a has no leader; every UAV except the lead 'x' needs one"}));
}

TEST(TopologyRejects, SeveralLeads) {
  EXPECT_EQ(problems_of("digraph g {\n a -> b;\n c -> d;\n e;\n}"),
            (Lines{"t.dot:3: 3 UAVs have no leader (a, c, e); expected exactly one lead: give "
                   "the others a leader, or declare the lead with the graph attribute lead=ID"}));
}

TEST(TopologyRejects, NoLead) {
  EXPECT_EQ(problems_of("digraph g { a -> b -> c -> a }"),
            (Lines{"t.dot: no lead UAV: every UAV has an in-edge; expected exactly one UAV "
                   "without a leader (or declare the lead with the graph attribute lead=ID)"}));
}

TEST(TopologyRejects, SeveralLeadersNoneMarked) {
  EXPECT_EQ(problems_of("digraph g {\n a -> b;\n a -> c;\n b -> c;\n}"),
            (Lines{"t.dot:4: UAV c has 2 leaders (a, b) and none is marked role=nominal; mark "
                   "exactly one"}));
}

TEST(TopologyRejects, SeveralNominalLeaders) {
  EXPECT_EQ(problems_of("digraph g {\n a -> b;\n a -> c [role=nominal];\n b -> c "
                        "[role=nominal];\n}"),
            (Lines{"t.dot:4: UAV c has 2 nominal leaders (a at line 3, b at line 4); expected "
                   "exactly one"}));
}

TEST(TopologyRejects, OnlyBackupEdges) {
  EXPECT_EQ(problems_of("digraph g {\n a -> b;\n a -> c [role=backup];\n b -> c [role=backup];\n}"),
            (Lines{"t.dot:3: UAV c: every in-edge is role=backup (from a, b); expected one "
                   "nominal leader"}));
}

TEST(TopologyRejects, NominalCycleCutOffFromTheLead) {
  EXPECT_EQ(problems_of("digraph g {\n a -> b;\n x -> y -> x [role=nominal];\n a -> x [role=backup];\n}"),
            (Lines{"t.dot:3: nominal edges x -> y -> x form a cycle, cut off from the lead "
                   "'a'; expected a tree rooted at the lead",
                   "t.dot: 2 UAVs not reachable from the lead 'a' along nominal edges: x, y"}));
}

TEST(TopologyRejects, BackupSourceInOwnSubtree) {
  EXPECT_EQ(problems_of("digraph g {\n a -> b -> c -> d;\n d -> b [role=backup];\n}"),
            (Lines{"t.dot:3: edge d -> b: backup source d is in b's own subtree (b -> c -> d); "
                   "switching to it would make a cycle"}));
}

TEST(TopologyRejects, IdPatternLengthKeywordAndCase) {
  const std::string too_long(kMaxIdLength + 1, 'x');
  EXPECT_EQ(problems_of("digraph g {\n a -> \"b-1\";\n a -> " + too_long +
                        ";\n a -> \"Node\";\n a -> Wing;\n a -> wing;\n a -> \"9x\";\n}"),
            (Lines{"t.dot:2: UAV id 'b-1': expected [A-Za-z][A-Za-z0-9_]* of at most 32 "
                   "characters (ids name DDS topics and files)",
                   "t.dot:3: UAV id '" + too_long +
                       "': expected [A-Za-z][A-Za-z0-9_]* of at most 32 characters (ids name "
                       "DDS topics and files)",
                   "t.dot:4: UAV id 'Node': a DOT keyword cannot be a UAV id",
                   "t.dot:6: UAV ids 'Wing' at line 5 and 'wing' differ only in letter case; "
                   "ids name files, which must stay distinct on case-insensitive file systems",
                   "t.dot:7: UAV id '9x': expected [A-Za-z][A-Za-z0-9_]* of at most 32 "
                   "characters (ids name DDS topics and files)"}));
}

TEST(TopologyRejects, UnknownAttributesAndBadRole) {
  EXPECT_EQ(problems_of("digraph g {\n mass=3;\n a -> b [rol=nominal];\n a -> c [role=boss];\n "
                        "a [weight_kg=2];\n}"),
            (Lines{"t.dot:3: UAV a: unknown attribute 'weight_kg'; wingman reads none and "
                   "accepts Graphviz drawing attributes",
                   "t.dot:3: edge a -> b: unknown attribute 'rol'; wingman reads 'role' "
                   "(nominal|backup) and accepts Graphviz drawing attributes",
                   "t.dot:4: edge a -> c: role=\"boss\"; expected role=nominal or role=backup",
                   "t.dot: graph: unknown attribute 'mass'; wingman reads 'lead' (a UAV id) and "
                   "accepts Graphviz drawing attributes"}));
}

TEST(TopologyRejects, SizeCap) {
  std::string text = "digraph g { lead -> {";
  for (std::size_t i = 1; i <= kMaxUavs; ++i) text += " u" + std::to_string(i);
  EXPECT_EQ(problems_of(text + " } }"),
            (Lines{"t.dot:1: more than 1000 UAVs ('u1000' is number 1001); the limit is 1000"}));
  std::vector<std::string> many;
  for (std::size_t i = 0; i <= kMaxUavs; ++i) many.push_back("u" + std::to_string(i));
  try {
    Formation::build("b", many, {}, {});
    FAIL() << "1001 UAVs accepted";
  } catch (const TopologyError& e) {
    EXPECT_STREQ(e.what(), "b: formation has 1001 UAVs; the limit is 1000");
  }
}

TEST(TopologyRejects, ReportsEveryProblemNotOnlyTheFirst) {
  const auto p = problems_of(
      "digraph g {\n lead -> a -> a;\n lead -> \"b c\";\n lead -> d [role=x];\n lead -> e;\n "
      "lead -> e;\n}");
  EXPECT_EQ(p.size(), 4u);
}

TEST(TopologyRejects, SyntaxAndLexicalErrorsWithLines) {
  EXPECT_EQ(problems_of(""), (Lines{"t.dot: file is empty; expected 'digraph NAME { ... }'"}));
  EXPECT_EQ(problems_of("  // only a comment\n"),
            (Lines{"t.dot: file is empty; expected 'digraph NAME { ... }'"}));
  EXPECT_EQ(problems_of("\n\ngraph g { a -- b }"),
            (Lines{"t.dot:3: 'graph' is undirected; a formation is a directed graph: write "
                   "'digraph'",
                   "t.dot:3: undirected edge '--' in a digraph; write '->'"}));
  EXPECT_EQ(problems_of("digraph g {\n a -> b [label=\"x\n}\n"),
            (Lines{"t.dot:2: unterminated string: the '\"' opened here is never closed"}));
  EXPECT_EQ(problems_of("digraph g {\n a -> b [label=x\n"),
            (Lines{"t.dot:2: the '[' opened here is never closed",
                   "t.dot:1: the '{' opened here is never closed"}));
  EXPECT_EQ(problems_of("digraph g {\n a -> b\n} c"),
            (Lines{"t.dot:3: text after the end of the graph: 'c'"}));
  EXPECT_EQ(problems_of("digraph g {\n a -> b;\n a => c;\n}"),
            (Lines{"t.dot:3: unexpected character '>'"}));
  EXPECT_EQ(problems_of("digraph g { a -> ; }"),
            (Lines{"t.dot: DOT syntax error: Wanted \"subgraph\", \"{\", or identifier to start "
                   "node or subgraph (token is \"<semicolon> ';'\")"}));
}

// ---- hostile inputs: a clear error, never a crash, hang or unbounded memory ----------------

TEST(TopologyHostile, NulAndBinaryBytes) {
  EXPECT_EQ(problems_of(std::string("digraph g {\n a \0 b }", 20)),
            (Lines{"t.dot:2: byte 0x00 is not text; a topology file is a DOT text file (binary "
                   "file?)"}));
  std::mt19937_64 rng(42);
  for (int round = 0; round < 200; ++round) {
    std::string junk(1 + rng() % 4096, '\0');
    for (char& c : junk) c = static_cast<char>(rng() & 0xff);
    if (round % 2) junk = "digraph g { " + junk;
    EXPECT_FALSE(problems_of(junk).empty()) << "round " << round;
  }
}

TEST(TopologyHostile, MegabyteIdAndString) {
  EXPECT_EQ(problems_of("digraph g { a -> " + std::string(1 << 20, 'x') + " }"),
            (Lines{"t.dot:1: token of 1048576 bytes; the limit is 4096 bytes"}));
  EXPECT_EQ(problems_of("digraph g { a -> \"" + std::string(1 << 20, 'x') + "\" }"),
            (Lines{"t.dot:1: token of 4097 bytes; the limit is 4096 bytes"}));
  EXPECT_EQ(problems_of("digraph g { a -> <" + std::string(1 << 20, '<')),
            (Lines{"t.dot:1: token of 4097 bytes; the limit is 4096 bytes"}));
}

TEST(TopologyHostile, TensOfThousandsOfNestedSubgraphs) {
  std::string text = "digraph g { lead -> x; ";
  for (int i = 0; i < 50000; ++i) text += "subgraph { ";
  for (int i = 0; i < 50000; ++i) text += "} ";
  EXPECT_EQ(problems_of(text + "}"),
            (Lines{"t.dot:1: subgraphs nested more than 64 deep; the limit is 64"}));
  std::string anon = "digraph g { ";
  for (int i = 0; i < 50000; ++i) anon += "{";
  EXPECT_EQ(problems_of(anon),
            (Lines{"t.dot:1: subgraphs nested more than 64 deep; the limit is 64"}));
  std::string ok = "digraph g { lead -> x; ";
  for (std::size_t i = 1; i < kMaxNesting; ++i) ok += "{ ";
  ok += "y";
  for (std::size_t i = 1; i < kMaxNesting; ++i) ok += " }";
  EXPECT_EQ(problems_of(ok + " x -> y }"), Lines{});
}

TEST(TopologyHostile, HundredsOfThousandsOfNodesAndEdges) {
  std::string nodes = "digraph g {\n";
  for (int i = 0; i < 300000; ++i) nodes += "n" + std::to_string(i) + "\n";
  EXPECT_EQ(problems_of(nodes + "}"),
            (Lines{"t.dot:1002: more than 1000 UAVs ('n1000' is number 1001); the limit is "
                   "1000"}));
  std::string edges = "digraph g { lead -> a;";
  for (int i = 0; i < 300000; ++i) edges += " a -> lead;";
  EXPECT_EQ(problems_of(edges + " }"),
            (Lines{"t.dot:1: more than 65536 edges (after expanding subgraphs); the limit is "
                   "65536"}));
  std::string group = "digraph g { {";
  for (int i = 0; i < 500; ++i) group += " a" + std::to_string(i);
  group += " } -> {";
  for (int i = 0; i < 400; ++i) group += " b" + std::to_string(i);
  EXPECT_EQ(problems_of(group + " } }"),
            (Lines{"t.dot:1: more than 65536 edges (after expanding subgraphs); the limit is "
                   "65536"}));
}

TEST(TopologyHostile, FilesMissingDirectoryAndTooLarge) {
  const fs::path dir = fs::temp_directory_path() / ("wingman_topology_test_" +
                                                    std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  fs::create_directories(dir);
  const std::string missing = (dir / "missing.dot").string();
  try {
    load_topology(missing);
    FAIL();
  } catch (const TopologyError& e) {
    EXPECT_EQ(std::string(e.what()), missing + ": cannot open file for reading");
  }
  try {
    load_topology(dir.string());
    FAIL();
  } catch (const TopologyError& e) {
    EXPECT_EQ(std::string(e.what()), dir.string() + ": is a directory; expected a DOT topology file");
  }
  const fs::path big = dir / "big.dot";
  {
    std::ofstream out(big, std::ios::binary);
    out << "digraph g { a -> b } " << std::string(kMaxFileBytes, ' ');
  }
  try {
    load_topology(big.string());
    FAIL();
  } catch (const TopologyError& e) {
    EXPECT_EQ(std::string(e.what()),
              big.string() + ": file is larger than 4194304 bytes, the limit for a topology file");
  }
  remove_if_passed(dir);
}

// ---- derived data on the examples ----------------------------------------------------------

TEST(TopologyExamples, EveryExampleParses) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(kSource / "topology")) {
    if (e.path().extension() != ".dot") continue;
    ++n;
    EXPECT_NO_THROW(load_topology(e.path().string())) << e.path();
  }
  EXPECT_GE(n, 6u);
}

TEST(TopologyExamples, Tree15DerivedData) {
  Formation f = load_topology((kSource / "topology/tree15.dot").string());
  ASSERT_EQ(f.size(), 15u);
  EXPECT_EQ(f.depth(), 3u);
  EXPECT_EQ(f.uav(f.lead()).subtree_size, 15u);
  EXPECT_EQ(f.uav(*f.find("a")).subtree_size, 7u);
  EXPECT_EQ(f.uav(*f.find("b2")).subtree_size, 3u);
  EXPECT_EQ(f.uav(*f.find("a12")).subtree_size, 1u);
  EXPECT_EQ(f.uav(*f.find("b21")).depth, 3u);
  EXPECT_EQ(ids(f, f.path_to_lead(*f.find("a12"))), (Lines{"a12", "a1", "a", "lead"}));
  EXPECT_EQ(ids(f, f.uav(*f.find("b")).children), (Lines{"b1", "b2"}));
  EXPECT_EQ(ids(f, f.topological_order()),
            (Lines{"lead", "a", "b", "a1", "a2", "b1", "b2", "a11", "a12", "a21", "a22", "b11",
                   "b12", "b21", "b22"}));
}

TEST(TopologyExamples, ChainStarVAndBackups) {
  Formation chain = load_topology((kSource / "topology/chain5.dot").string());
  EXPECT_EQ(chain.size(), 5u);
  EXPECT_EQ(chain.depth(), 4u);
  EXPECT_EQ(ids(chain, chain.path_to_lead(*chain.find("uav4"))),
            (Lines{"uav4", "uav3", "uav2", "uav1", "lead"}));
  Formation star = load_topology((kSource / "topology/star10.dot").string());
  EXPECT_EQ(star.uav(star.lead()).children.size(), 9u);
  EXPECT_EQ(star.depth(), 1u);
  Formation v = load_topology((kSource / "topology/v7.dot").string());
  EXPECT_EQ(v.size(), 7u);
  EXPECT_EQ(v.depth(), 3u);
  EXPECT_EQ(ids(v, v.uav(v.lead()).children), (Lines{"left1", "right1"}));
  Formation b = load_topology((kSource / "topology/backup9.dot").string());
  EXPECT_EQ(b.backup_count(), 5u);
  const Uav& slot = b.uav(*b.find("slot"));
  EXPECT_EQ(b.uav(*slot.leader).id, "tail");
  EXPECT_EQ(ids(b, slot.backups), (Lines{"left1", "right1"}));
  EXPECT_EQ(b.uav(*b.find("sweep2")).depth, 4u);
  Formation p = load_topology((kSource / "topology/paper.dot").string());
  EXPECT_EQ(ids(p, p.topological_order()), (Lines{"lead", "wing"}));
}

// ---- generated formations ------------------------------------------------------------------

TEST(TopologyGenerate, EveryShapeAndSizeValidates) {
  for (Shape s : {Shape::kChain, Shape::kStar, Shape::kTree, Shape::kV, Shape::kRandom}) {
    for (std::size_t n = 1; n <= kMaxUavs; ++n) {
      GenerateOptions o;
      o.shape = s;
      o.n = n;
      o.branching = 1 + n % 4;
      o.seed = n;
      Formation f = parse_topology(generate_dot(o), "gen");
      ASSERT_EQ(f.size(), n);
      ASSERT_EQ(f.uav(f.lead()).id, "lead");
      ASSERT_EQ(f.topological_order().size(), n);
      // Leaders always come before their followers.
      std::vector<std::size_t> pos(n);
      for (std::size_t k = 0; k < n; ++k) pos[f.topological_order()[k]] = k;
      for (UavIndex i = 0; i < n; ++i) {
        if (f.uav(i).leader) {
          ASSERT_LT(pos[*f.uav(i).leader], pos[i]);
        }
      }
      if (s == Shape::kChain) {
        ASSERT_EQ(f.depth(), n - 1);
      } else if (s == Shape::kStar) {
        ASSERT_EQ(f.depth(), n > 1 ? 1u : 0u);
      } else if (s == Shape::kV) {
        ASSERT_EQ(f.depth(), n / 2);
      }
    }
  }
}

TEST(TopologyGenerate, ReproducibleForASeed) {
  GenerateOptions o;
  o.shape = Shape::kRandom;
  o.n = 200;
  o.seed = 7;
  const std::string a = generate_dot(o), b = generate_dot(o);
  EXPECT_EQ(a, b);
  o.seed = 8;
  EXPECT_NE(a, generate_dot(o));
  EXPECT_GT(parse_topology(a, "gen").backup_count(), 20u);
}

TEST(TopologyGenerate, RejectsBadSizes) {
  GenerateOptions o;
  o.n = 0;
  EXPECT_THROW(generate_dot(o), std::invalid_argument);
  o.n = kMaxUavs + 1;
  EXPECT_THROW(generate_dot(o), std::invalid_argument);
  o.n = 3;
  o.branching = 0;
  EXPECT_THROW(generate_dot(o), std::invalid_argument);
}

TEST(TopologyDraw, LeadHighlightedBackupsDashed) {
  Formation b = load_topology((kSource / "topology/backup9.dot").string());
  const std::string dot = draw_dot(b);
  EXPECT_NE(dot.find("\"lead\" [label=\"lead\", shape=doubleoctagon"), std::string::npos);
  EXPECT_NE(dot.find("\"tail\" -> \"slot\" [role=nominal, penwidth=1.6]"), std::string::npos);
  EXPECT_NE(dot.find("\"left1\" -> \"slot\" [role=backup, style=dashed"), std::string::npos);
  // The drawing is itself a valid topology file with the same structure.
  Formation again = parse_topology(dot, "drawn");
  EXPECT_EQ(again.size(), b.size());
  EXPECT_EQ(again.backup_count(), b.backup_count());
}

// ---- the bad-file corpus: tests/topology/bad/NAME.dot must produce NAME.expected -----------

TEST(TopologyCorpus, EveryBadFileGivesItsMessages) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(kSource / "tests/topology/bad")) {
    if (e.path().extension() != ".dot") continue;
    ++n;
    const fs::path expected = fs::path(e.path()).replace_extension(".expected");
    ASSERT_TRUE(fs::exists(expected)) << expected;
    Lines want;
    std::istringstream in(read(expected));
    for (std::string line; std::getline(in, line);) want.push_back(line);
    Lines got;
    try {
      parse_topology(read(e.path()), e.path().filename().string());
      ADD_FAILURE() << e.path() << " accepted";
    } catch (const TopologyError& err) {
      for (const auto& p : err.problems()) got.push_back(p.to_string());
    }
    EXPECT_EQ(got, want) << e.path();
  }
  EXPECT_GE(n, 25u);
}
