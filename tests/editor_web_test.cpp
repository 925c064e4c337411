// tests/editor_web_test.cpp: `wingman topology edit`, the real executable on a free loopback port.
//
// EditorHttp.*: a small HTTP client in this process: bad requests (malformed JSON, an unknown UAV
// or op, an id that is not valid, a stale file, a formation with problems) get a 4xx and change
// nothing, neither the edited text nor the file.
// EditorBrowser.*: the page in headless Chromium (puppeteer-core, tests/web/editor_check.js, the
// Node packages of tests/web): a chain built into a tree by clicks, a cycle refused with the
// checker's message, the saved file accepted by `wingman topology check`; an example saved
// unchanged is byte-identical. Node, its packages and chromium are needed: without them these
// tests fail, never skip. No DDS.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "test_support.h"
#include "web_support.h"
#include "wingman/scenario/scenario.h"
#include "wingman/topology/formation.h"
#include "wingman/util/process.h"

namespace {

namespace fs = std::filesystem;
namespace http = boost::beast::http;
namespace topo = wingman::topology;
using json = nlohmann::json;
using namespace std::chrono_literals;
using wingman::testing::read;
using wingman::testing::web::kSource;
using wingman::testing::web::kWingman;
using wingman::testing::web::out_dir;
using wingman::testing::web::require_tools;

void write(const fs::path& p, const std::string& text) {
  wingman::util::write_file_atomic(p.string(), text);
}

/// `wingman topology edit FILE --http 127.0.0.1:0` (any free port), stopped with SIGINT.
class Editor {
 public:
  Editor(const fs::path& file, const fs::path& dir, const std::string& log_name = "editor.log")
      : log_(dir / log_name) {
    fs::remove(log_);
    pid_ = wingman::util::spawn(
        {kWingman.string(), "topology", "edit", file.string(), "--http", "127.0.0.1:0"},
        log_.string());
    if (!wingman::testing::wait_for_text(log_, " (Ctrl-C to stop)", 60s)) return;
    const std::string log = read(log_);
    const auto at = log.find("http://127.0.0.1:");
    if (at == std::string::npos) return;
    url_ = log.substr(at, log.find(' ', at) - at);
    port_ = static_cast<std::uint16_t>(std::stoi(url_.substr(17)));
  }
  ~Editor() {
    if (pid_ > 0) wingman::testing::wait_or_kill(pid_, 1ms);
  }
  /// SIGINT; the exit code (-1: it had to be killed).
  int stop() {
    ::kill(pid_, SIGINT);
    const auto st = wingman::testing::wait_or_kill(pid_, 30s);
    pid_ = -1;
    return st && WIFEXITED(*st) ? WEXITSTATUS(*st) : -1;
  }
  const std::string& url() const { return url_; }
  std::uint16_t port() const { return port_; }
  std::string log() const { return read(log_); }

 private:
  fs::path log_;
  int pid_ = -1;
  std::string url_;
  std::uint16_t port_ = 0;
};

struct Answer : wingman::testing::web::Reply {
  json state() const { return json::parse(body); }
};

Answer request(std::uint16_t port, http::verb verb, const std::string& target, const std::string& body = "") {
  return {wingman::testing::web::request(port, verb, target, body)};
}

Answer post(std::uint16_t port, const std::string& target, const json& body) {
  return request(port, http::verb::post, target, body.dump());
}

std::string text_of(std::uint16_t port) {
  return request(port, http::verb::get, "/api/state").state()["text"].get<std::string>();
}

/// Runs editor_check.js in `mode`; its JSON line.
json browse(const Editor& ed, const fs::path& dir, const std::string& mode) {
  const fs::path log = dir / "page.log";
  const int pid =
      wingman::util::spawn({WINGMAN_NODE, (kSource / "tests/web/editor_check.js").string(),
                            ed.url(), dir.string(), mode, "150", WINGMAN_CHROMIUM},
                           log.string());
  const auto st = wingman::testing::wait_or_kill(pid, 180s);
  EXPECT_TRUE(st && WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << read(log);
  std::istringstream lines(read(log));
  json r;
  for (std::string l; std::getline(lines, l);)
    if (!l.empty() && l[0] == '{') r = json::parse(l);
  return r;
}

TEST(EditorHttp, BadRequestsGet4xxAndChangeNothing) {
  const fs::path dir = out_dir("http");
  const fs::path file = dir / "v7.dot";
  const std::string original = read(kSource / "topology/v7.dot");
  write(file, original);
  Editor ed(file, dir);
  ASSERT_NE(ed.port(), 0) << ed.log();
  const auto p = ed.port();

  EXPECT_EQ(request(p, http::verb::get, "/").status, 200);
  EXPECT_NE(request(p, http::verb::get, "/").body.find("editor.js"), std::string::npos);
  EXPECT_EQ(request(p, http::verb::get, "/vendor/viz-global.js").status, 200);
  EXPECT_EQ(request(p, http::verb::get, "/app.js").status, 404);  // the dashboard's, not served
  EXPECT_EQ(request(p, http::verb::get, "/nope").status, 404);
  EXPECT_EQ(request(p, http::verb::get, "/api/edit").status, 405);
  EXPECT_EQ(request(p, http::verb::post, "/api/state").status, 405);

  struct Bad {
    std::string body;
    int status;
    std::string says;
  };
  const std::vector<Bad> bad = {
      {"{\"op\": \"rename_uav\", ", 400, "malformed JSON"},
      {"[1, 2]", 400, "malformed JSON"},
      {R"({"op": 7})", 400, "string field 'op'"},
      {R"({"op": "fly"})", 400, "unknown op 'fly'"},
      {R"({"op": "rename_uav", "id": "ghost", "to": "x"})", 404, "no UAV 'ghost'"},
      {R"({"op": "rename_uav", "id": "left1"})", 400, "string field 'to'"},
      {R"({"op": "rename_uav", "id": "left1", "to": "9lives"})", 422, "UAV id '9lives'"},
      {R"({"op": "rename_uav", "id": "left1", "to": "right1"})", 422, "exists already"},
      {R"({"op": "add_edge", "from": "lead", "to": "ghost"})", 404, "no UAV 'ghost'"},
      {R"({"op": "add_edge", "from": "lead", "to": "left1"})", 422, "exists already"},
      {R"({"op": "remove_edge", "from": "left1", "to": "lead"})", 404, "no edge left1 -> lead"},
      {R"({"op": "set_role", "from": "lead", "to": "left1", "role": "boss"})", 400, "role 'boss'"},
      {R"({"op": "retarget_edge", "from": "lead", "to": "left1", "new_from": "lead", "new_to": "nobody"})",
       404, "no UAV 'nobody'"},
  };
  for (const auto& b : bad) {
    const Answer a = request(p, http::verb::post, "/api/edit", b.body);
    EXPECT_EQ(a.status, b.status) << b.body << ": " << a.body;
    EXPECT_NE(a.body.find(b.says), std::string::npos) << b.body << ": " << a.body;
  }
  EXPECT_EQ(post(p, "/api/undo", json::object()).status, 409);  // nothing was changed
  EXPECT_EQ(request(p, http::verb::post, "/api/edit", std::string(70 << 10, ' ')).status, 413);
  EXPECT_EQ(text_of(p), original);

  // A cycle: the checker's message, on its edges; saving is refused, then forced.
  Answer a = post(p, "/api/edit",
                  {{"op", "retarget_edge"},
                   {"from", "lead"},
                   {"to", "left1"},
                   {"new_from", "left3"},
                   {"new_to", "left1"}});
  ASSERT_EQ(a.status, 200) << a.body;
  const json s = a.state();
  ASSERT_FALSE(s["problems"].empty());
  EXPECT_NE(s["problems"][0]["message"].get<std::string>().find(
                "nominal edges left1 -> left2 -> left3 -> left1 form a cycle"),
            std::string::npos)
      << s["problems"].dump(1);
  EXPECT_EQ(s["problems"][0]["edges"].size(), 3u);
  a = post(p, "/api/save", json::object());
  EXPECT_EQ(a.status, 422) << a.body;
  EXPECT_NE(a.body.find("form a cycle"), std::string::npos) << a.body;
  EXPECT_EQ(read(file), original);
  EXPECT_EQ(post(p, "/api/save", {{"force", "yes"}}).status, 400);
  EXPECT_EQ(read(file), original);

  // A file changed on disk since it was loaded is never written over.
  const std::string theirs = original + "// changed by someone else\n";
  write(file, theirs);
  a = post(p, "/api/save", {{"force", true}});
  EXPECT_EQ(a.status, 409) << a.body;
  EXPECT_NE(a.body.find("changed on disk since it was loaded"), std::string::npos) << a.body;
  EXPECT_EQ(read(file), theirs);

  // Reload takes their text; undo and redo step through; a valid edit saves.
  ASSERT_EQ(post(p, "/api/reload", json::object()).status, 200);
  EXPECT_EQ(text_of(p), theirs);
  ASSERT_EQ(post(p, "/api/undo", json::object()).status, 200);
  EXPECT_NE(text_of(p).find("left3 -> left1"), std::string::npos);
  ASSERT_EQ(post(p, "/api/redo", json::object()).status, 200);
  EXPECT_EQ(text_of(p), theirs);
  EXPECT_EQ(post(p, "/api/redo", json::object()).status, 409);
  ASSERT_EQ(post(p, "/api/edit", {{"op", "rename_uav"}, {"id", "right3"}, {"to", "tail"}}).status,
            200);
  a = post(p, "/api/save", json::object());
  ASSERT_EQ(a.status, 200) << a.body;
  EXPECT_FALSE(a.state()["dirty"].get<bool>());
  const std::string saved = read(file);
  EXPECT_NE(saved.find("right2 -> tail;"), std::string::npos) << saved;
  EXPECT_NE(saved.find("// changed by someone else"), std::string::npos) << saved;
  const auto check =
      wingman::util::run_process({kWingman.string(), "topology", "check", file.string()}, "", 60s);
  EXPECT_EQ(check.exit_code, 0) << check.err;

  // A new file from a generator's shape.
  a = post(p, "/api/new", {{"shape", "tree"}, {"n", 7}});
  ASSERT_EQ(a.status, 200) << a.body;
  EXPECT_EQ(a.state()["nodes"].size(), 7u);
  EXPECT_TRUE(a.state()["problems"].empty());
  EXPECT_EQ(post(p, "/api/new", {{"shape", "blob"}}).status, 400);
  EXPECT_EQ(post(p, "/api/new", {{"shape", "chain"}, {"n", 0}}).status, 422);
  EXPECT_EQ(ed.stop(), 0) << ed.log();
  EXPECT_EQ(read(file), saved);
}

TEST(EditorHttp, ANewFileStartsFromAShapeAndAnUnreadableOneIsRefused) {
  const fs::path dir = out_dir("new");
  using wingman::util::run_process;
  auto r =
      run_process({kWingman.string(), "topology", "edit", (kSource / "topology/v7.dot").string(),
                   "--shape", "star", "--http", "127.0.0.1:0"},
                  "", 60s);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--shape starts a new file"), std::string::npos) << r.err;
  write(dir / "broken.dot", "digraph g { a -> \n");
  r = run_process({kWingman.string(), "topology", "edit", (dir / "broken.dot").string(), "--http",
                   "127.0.0.1:0"},
                  "", 60s);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("broken.dot:1: the '{' opened here is never closed"), std::string::npos)
      << r.err;
  r = run_process(
      {kWingman.string(), "topology", "edit", (dir / "x.dot").string(), "--http", "nope"}, "", 60s);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--http nope: the port must be a number"), std::string::npos) << r.err;

  const fs::path file = dir / "fresh.dot";
  const int pid = wingman::util::spawn({kWingman.string(), "topology", "edit", file.string(),
                                        "--shape", "v", "--n", "5", "--http", "127.0.0.1:0"},
                                       (dir / "editor.log").string());
  ASSERT_TRUE(wingman::testing::wait_for_text(dir / "editor.log", "(a new file)", 60s))
      << read(dir / "editor.log");
  const std::string log = read(dir / "editor.log");
  const auto port =
      static_cast<std::uint16_t>(std::stoi(log.substr(log.find("http://127.0.0.1:") + 17)));
  const json s = request(port, http::verb::get, "/api/state").state();
  EXPECT_EQ(s["nodes"].size(), 5u);
  EXPECT_FALSE(s["exists"].get<bool>());
  EXPECT_FALSE(fs::exists(file));
  ASSERT_EQ(post(port, "/api/save", json::object()).status, 200);
  EXPECT_EQ(topo::load_topology(file.string()).size(), 5u);
  ::kill(pid, SIGINT);
  const auto st = wingman::testing::wait_or_kill(pid, 30s);
  EXPECT_TRUE(st && WIFEXITED(*st) && WEXITSTATUS(*st) == 0);
}

TEST(EditorHttp, AScenariosUavsFollowARenameAndANewUavIsNamedAsMissingUnlessStarCoversIt) {
  const fs::path dir = out_dir("scenario");
  fs::create_directories(dir / "scenarios");
  fs::create_directories(dir / "topology");
  for (const char* f : {"topology/v7.dot", "scenarios/v7_switch.yaml", "topology/backup9.dot",
                        "scenarios/backup9_lost.yaml"})
    write(dir / f, read(kSource / f));
  const fs::path yaml = dir / "scenarios/v7_switch.yaml";
  const std::string dot0 = read(dir / "topology/v7.dot"), yaml0 = read(yaml);
  {
    Editor ed(yaml, dir);
    ASSERT_NE(ed.port(), 0) << ed.log();
    EXPECT_NE(ed.log().find("(the topology of "), std::string::npos) << ed.log();
    const auto p = ed.port();
    json s = request(p, http::verb::get, "/api/state").state();
    EXPECT_EQ(fs::path(s["file"].get<std::string>()), (dir / "topology/v7.dot").lexically_normal());
    EXPECT_TRUE(s["problems"].empty()) << s["problems"].dump(1);

    Answer a = post(p, "/api/edit", {{"op", "rename_uav"}, {"id", "left3"}, {"to", "port3"}});
    ASSERT_EQ(a.status, 200) << a.body;
    s = a.state();
    EXPECT_TRUE(s["problems"].empty()) << s["problems"].dump(1);
    std::string y = s["scenario_text"].get<std::string>();
    EXPECT_NE(y.find("\n  port3:\n"), std::string::npos) << y;
    EXPECT_NE(y.find("{at: 30 s, switch: port3, to: right2}"), std::string::npos) << y;
    EXPECT_NE(y.find("{at: 60 s, switch: port3, to: left2}"), std::string::npos) << y;
    EXPECT_EQ(y.find("left3:"), std::string::npos) << y;

    ASSERT_EQ(post(p, "/api/edit", {{"op", "add_uav"}, {"id", "extra"}}).status, 200);
    a = post(p, "/api/edit", {{"op", "add_edge"}, {"from", "right3"}, {"to", "extra"}});
    ASSERT_EQ(a.status, 200) << a.body;
    s = a.state();
    ASSERT_EQ(s["problems"].size(), 1u) << s["problems"].dump(1);
    EXPECT_NE(s["problems"][0]["message"].get<std::string>().find(
                  "UAV 'extra' of the topology has no entry under uavs:"),
              std::string::npos)
        << s["problems"].dump(1);
    EXPECT_EQ(s["problems"][0]["uavs"], json::array({"extra"}));
    a = post(p, "/api/save", json::object());
    EXPECT_EQ(a.status, 422) << a.body;
    EXPECT_EQ(read(yaml), yaml0);
    EXPECT_EQ(read(dir / "topology/v7.dot"), dot0);
    ASSERT_EQ(post(p, "/api/undo", json::object()).status, 200);
    ASSERT_EQ(post(p, "/api/undo", json::object()).status, 200);
    a = post(p, "/api/save", json::object());
    ASSERT_EQ(a.status, 200) << a.body;
    EXPECT_EQ(ed.stop(), 0) << ed.log();
  }
  // Both files written, and the scenario loader (wingman sim's) accepts them.
  const auto sc = wingman::scenario::load_scenario(yaml.string());
  EXPECT_TRUE(sc.formation.find("port3").has_value());
  EXPECT_NE(read(yaml).find("switch: port3"), std::string::npos);
  EXPECT_EQ(read(yaml).size(), yaml0.size());

  // With a "*" entry, a new UAV is covered by it.
  Editor ed(dir / "scenarios/backup9_lost.yaml", dir, "editor2.log");
  ASSERT_NE(ed.port(), 0) << ed.log();
  ASSERT_EQ(post(ed.port(), "/api/edit", {{"op", "add_uav"}, {"id", "extra"}}).status, 200);
  const Answer a =
      post(ed.port(), "/api/edit", {{"op", "add_edge"}, {"from", "sweep2"}, {"to", "extra"}});
  ASSERT_EQ(a.status, 200) << a.body;
  EXPECT_TRUE(a.state()["problems"].empty()) << a.state()["problems"].dump(1);
  EXPECT_EQ(ed.stop(), 0) << ed.log();
}

TEST(EditorBrowser, AChainBuiltIntoATreeByClicksRefusesACycleAndSavesAFileTheCheckerAccepts) {
  ASSERT_NO_FATAL_FAILURE(require_tools());
  const fs::path dir = out_dir("tree");
  const fs::path file = dir / "formation.dot";
  const std::string original = read(kSource / "topology/chain5.dot");
  write(file, original);
  Editor ed(file, dir);
  ASSERT_NE(ed.port(), 0) << ed.log();
  const json r = browse(ed, dir, "tree");
  ASSERT_TRUE(r.is_object());
  EXPECT_EQ(r["console"].size(), 0u) << r["console"].dump(1);
  ASSERT_EQ(r["steps"].size(), 7u) << r.dump(1);
  for (std::size_t k : {0u, 1u, 2u, 4u, 5u, 6u})
    EXPECT_TRUE(r["steps"][k]["problems"].empty()) << r["steps"][k].dump();

  // The cycle: the checker's own message, on both edges of it, in the page and in the refusal.
  const std::string cycle =
      "nominal edges uav1 -> uav2 -> uav1 form a cycle, cut off from the lead 'lead'";
  EXPECT_NE(r["cycle"]["message"].get<std::string>().find(cycle), std::string::npos)
      << r["cycle"].dump(1);
  std::set<std::string> marked;
  for (const auto& e : r["cycle"]["marked"]) marked.insert(e.get<std::string>());
  EXPECT_TRUE(marked.count("uav1->uav2") && marked.count("uav2->uav1")) << r["cycle"].dump(1);
  EXPECT_NE(r["cycle"]["title"].get<std::string>().find(cycle), std::string::npos)
      << r["cycle"].dump(1);
  EXPECT_NE(r["cycle"]["panel"].get<std::string>().find(cycle), std::string::npos)
      << r["cycle"].dump(1);
  EXPECT_NE(r["refusal"].get<std::string>().find("not saved"), std::string::npos) << r["refusal"];
  EXPECT_NE(r["refusal"].get<std::string>().find(cycle), std::string::npos) << r["refusal"];
  EXPECT_NE(r["refusal"].get<std::string>().find("HTTP 422"), std::string::npos) << r["refusal"];

  EXPECT_NE(r["saved"].get<std::string>().find("saved"), std::string::npos) << r["saved"];
  EXPECT_FALSE(r["final"]["dirty"].get<bool>());
  const auto check =
      wingman::util::run_process({kWingman.string(), "topology", "check", file.string()}, "", 60s);
  EXPECT_EQ(check.exit_code, 0) << check.err << read(file);
  const topo::Formation f = topo::load_topology(file.string());
  auto leader = [&](const std::string& id) { return f.uav(*f.uav(*f.find(id)).leader).id; };
  EXPECT_EQ(leader("uav1"), "lead");
  EXPECT_EQ(leader("uav2"), "uav1");
  EXPECT_EQ(leader("uav3"), "uav2");  // marked nominal by a click
  EXPECT_EQ(leader("tail"), "lead");
  ASSERT_EQ(f.uav(*f.find("uav3")).backups.size(), 1u);
  EXPECT_EQ(f.uav(f.uav(*f.find("uav3")).backups[0]).id, "uav1");
  EXPECT_NE(read(file).find("uav2 -> uav3 [role=nominal];"), std::string::npos) << read(file);
  const std::string saved = read(file);
  EXPECT_EQ(saved.rfind("// A 5-UAV chain (column): each UAV tracks the one in front of it.\n", 0),
            0u)
      << saved;
  EXPECT_NE(saved.find("  rankdir=LR;\n"), std::string::npos) << saved;
  EXPECT_TRUE(fs::exists(dir / "editor.png"));
  EXPECT_GT(fs::file_size(dir / "editor.png"), 10000u);
  EXPECT_EQ(ed.stop(), 0) << ed.log();
}

TEST(EditorBrowser, AnExampleLoadedAndSavedUnchangedIsByteIdentical) {
  ASSERT_NO_FATAL_FAILURE(require_tools());
  const fs::path dir = out_dir("unchanged");
  const fs::path file = dir / "backup9.dot";
  const std::string original = read(kSource / "topology/backup9.dot");
  write(file, original);
  Editor ed(file, dir);
  ASSERT_NE(ed.port(), 0) << ed.log();
  const json r = browse(ed, dir, "unchanged");
  ASSERT_TRUE(r.is_object());
  EXPECT_EQ(r["console"].size(), 0u) << r["console"].dump(1);
  EXPECT_NE(r["saved"].get<std::string>().find("saved"), std::string::npos) << r["saved"];
  EXPECT_EQ(read(file), original);
  EXPECT_EQ(ed.stop(), 0) << ed.log();
}

}  // namespace
