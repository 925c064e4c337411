// tests/reparent_test.cpp: live re-parenting (issue 30 item 2; docs/browser.md#live-re-parenting).
//
// LiveControl.*: the monitor's check of an operator's switch (monitor/src/live_control.h) on v7:
// what it refuses, with which status and reason, and that nothing is sent then.
// ControlPort.*: web::LiveServer's POST /api/switch with raw HTTP (Boost.Beast): off without a
// token (403), 401 without the header, 403 with another token; only a good token reaches the
// handler.
// Reparent.*: a real realtime run of v7 (`wingman run --clock realtime --http-control
// --write-events`): bad requests over plain HTTP change nothing, a follower re-parented from the
// dashboard in headless Chromium (tests/web/reparent_check.js: a cycle refused in the page with
// its reason, then a live candidate chosen), the "operator" event in the page and in
// summary.json, and `wingman sim --events` replaying the same switches at the same steps.
// Node, puppeteer-core and chromium are needed (as web_test's). Own DDS domain 37.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>
#include <tuple>

#include "live_control.h"
#include "test_support.h"
#include "web_support.h"
#include "wingman/scenario/scenario.h"
#include "wingman/util/process.h"
#include "wingman/web/live_server.h"

namespace {

namespace fs = std::filesystem;
namespace http = boost::beast::http;
using json = nlohmann::json;
using namespace std::chrono_literals;
using wingman::monitor::LiveControl;
using wingman::testing::read;
using wingman::testing::wait_or_kill;
using wingman::testing::scenario_text;
using wingman::testing::write_text;
using wingman::testing::web::Child;
using wingman::testing::web::kBin;
using wingman::testing::web::kSource;
using wingman::testing::web::out_dir;
using wingman::testing::web::request;
using wingman::testing::web::require_tools;

wingman::scenario::Scenario v7() { return wingman::scenario::load_scenario((kSource / "scenarios/v7.yaml").string()); }

struct Sent {
  std::string uav, to;
  std::int64_t step;
};

class LiveControlTest : public ::testing::Test {
 protected:
  void SetUp() override {
    n_ = s_.formation.size();
    for (std::size_t i = 0; i < n_; ++i) leaders_.push_back(s_.formation.uav(i).leader);
    lost_.assign(n_, false);
    through_.assign(n_, 990);
  }
  std::size_t id(const std::string& u) const { return *s_.formation.find(u); }
  wingman::web::CommandAnswer ask(const std::string& body) { return control_.request(body); }
  std::string error(const wingman::web::CommandAnswer& a) const { return json::parse(a.body)["error"].get<std::string>(); }

  wingman::scenario::Scenario s_ = v7();
  std::size_t n_ = 0;
  std::vector<Sent> sent_;
  LiveControl control_{s_, 1000, [this](const std::string& u, const std::string& t, std::int64_t k) {
                         sent_.push_back({u, t, k});
                       }};
  std::vector<std::optional<wingman::topology::UavIndex>> leaders_;
  std::vector<bool> lost_;
  std::vector<std::int64_t> through_;
};

TEST_F(LiveControlTest, RefusesWhatTheRuleRefusesWithItsReasonAndSendsNothing) {
  const std::string ok = R"({"uav": "left3", "to": "left1"})";
  auto a = ask(ok);  // before START
  EXPECT_EQ(a.status, 409);
  EXPECT_EQ(error(a), "the run is not running (not started yet, or ended)");
  control_.update(true, 1234, leaders_, lost_, through_);
  const std::vector<std::tuple<std::string, int, std::string>> bad = {
      {"{", 400, "malformed JSON; expected {\"uav\": FOLLOWER, \"to\": NEW_LEADER}"},
      {"[1, 2]", 400, "expected exactly {\"uav\": FOLLOWER, \"to\": NEW_LEADER} (two strings)"},
      {R"({"uav": "left3"})", 400, "expected exactly {\"uav\": FOLLOWER, \"to\": NEW_LEADER} (two strings)"},
      {R"({"uav": "left3", "to": 7})", 400, "expected exactly {\"uav\": FOLLOWER, \"to\": NEW_LEADER} (two strings)"},
      {R"({"uav": "ghost", "to": "left1"})", 404, "no UAV 'ghost' in the formation"},
      {R"({"uav": "left3", "to": "ghost"})", 404, "no UAV 'ghost' in the formation"},
      {R"({"uav": "lead", "to": "left1"})", 409, "lead is the lead: it follows no one"},
      {R"({"uav": "left3", "to": "left3"})", 409, "left3 cannot follow itself"},
      {R"({"uav": "left3", "to": "left2"})", 409, "left3 already follows left2"},
      {R"({"uav": "left1", "to": "left3"})", 409, "switching left1 to left3 would make a cycle (left3 follows left1)"},
      {R"({"uav": "left3", "to": "right1"})", 409, "left3 takes no samples from right1 (its live candidates: left2, left1)"},
  };
  for (const auto& [body, status, why] : bad) {
    a = ask(body);
    EXPECT_EQ(a.status, status) << body;
    EXPECT_EQ(error(a), why) << body;
  }
  auto lost = lost_;
  lost[id("left1")] = true;
  control_.update(true, 1234, leaders_, lost, through_);
  a = ask(ok);
  EXPECT_EQ(a.status, 409);
  EXPECT_EQ(error(a), "left1 has left the formation: left3 would follow a lost UAV");
  EXPECT_TRUE(sent_.empty());

  // Accepted: 1 s (1000 steps) ahead, on a recorded step (every 10th).
  control_.update(true, 1234, leaders_, lost_, through_);
  a = ask(ok);
  ASSERT_EQ(a.status, 202) << a.body;
  const json j = json::parse(a.body);
  EXPECT_EQ(j["step"], 2240);
  EXPECT_DOUBLE_EQ(j["t"].get<double>(), 2.24);
  ASSERT_EQ(sent_.size(), 1u);
  EXPECT_EQ(sent_[0].uav, "left3");
  EXPECT_EQ(sent_[0].to, "left1");
  EXPECT_EQ(sent_[0].step, 2240);
  // Pending (its records do not cover step 2240 yet): it counts as done.
  a = ask(ok);
  EXPECT_EQ(error(a), "left3 already follows left1");
  // Too late in the run: the switch would come after its last step.
  control_.update(true, s_.steps - 10, leaders_, lost_, through_);
  a = ask(R"({"uav": "right3", "to": "right1"})");
  EXPECT_EQ(a.status, 409);
  EXPECT_EQ(error(a), "the run ends (step 90000) before a switch could take effect");
  control_.update(false, s_.steps, leaders_, lost_, through_);
  EXPECT_EQ(ask(R"({"uav": "right3", "to": "right1"})").status, 409);
  EXPECT_EQ(sent_.size(), 1u);
}

// ---------------------------------------------------------------------------------------------


TEST(ControlPort, IsReadOnlyWithoutATokenAndNeedsTheTokenWithOne) {
  const auto s = v7();
  {
    wingman::web::LiveServer off(s, {});
    const auto r = request(off.port(), http::verb::post, "/api/switch", R"({"uav": "left3", "to": "left1"})",
                           "Bearer x");
    EXPECT_EQ(r.status, 403);
    EXPECT_NE(r.body.find("live control is off"), std::string::npos) << r.body;
    EXPECT_EQ(request(off.port(), http::verb::get, "/api/switch", "").status, 405);
    EXPECT_EQ(request(off.port(), http::verb::post, "/api/formation", "{}").status, 405);
    EXPECT_FALSE(json::parse(request(off.port(), http::verb::get, "/api/formation", "").body)["control"].get<bool>());
  }
  int calls = 0;
  wingman::web::Options o;
  o.control_token = "0123456789abcdef0123456789abcdef";
  o.on_switch = [&](const std::string& body) {
    ++calls;
    return wingman::web::CommandAnswer{202, body};
  };
  wingman::web::LiveServer on(s, o);
  const std::string body = R"({"uav": "left3", "to": "left1"})";
  auto r = request(on.port(), http::verb::post, "/api/switch", body);
  EXPECT_EQ(r.status, 401);
  EXPECT_NE(r.body.find("Authorization: Bearer TOKEN"), std::string::npos) << r.body;
  EXPECT_EQ(request(on.port(), http::verb::post, "/api/switch", body, "Bearer 0123456789abcdef0123456789abcdee").status, 403);
  EXPECT_EQ(request(on.port(), http::verb::post, "/api/switch", body, "Bearer 0123456789abcdef").status, 403);
  EXPECT_EQ(request(on.port(), http::verb::post, "/api/switch", body, "Basic 0123456789abcdef0123456789abcdef").status, 401);
  EXPECT_EQ(calls, 0);
  r = request(on.port(), http::verb::post, "/api/switch", body, "Bearer " + o.control_token);
  EXPECT_EQ(r.status, 202);
  EXPECT_EQ(r.body, body);
  EXPECT_EQ(calls, 1);
  const json f = json::parse(request(on.port(), http::verb::get, "/api/formation", "").body);
  EXPECT_TRUE(f["control"].get<bool>());
  for (const auto& u : f["uavs"]) {
    if (u["id"] == "left3") {
      EXPECT_EQ(u["candidates"], json::array({"left2", "left1"}));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// A real run.

/// The switch events of a summary.json, as comparable text ("step uav from->to cause").
std::vector<std::string> switches(const json& summary) {
  std::vector<std::string> out;
  for (const auto& e : summary["events"])
    if (e["kind"] == "switch")
      out.push_back(std::to_string(e["step"].get<std::int64_t>()) + " " + e["uav"].get<std::string>() + " " +
                    e["from"].get<std::string>() + "->" + e["to"].get<std::string>() + " " + e["cause"].get<std::string>());
  return out;
}

TEST(Reparent, AFollowerReParentedFromTheDashboardIsRecordedAndReplaysInSim) {
  ASSERT_NO_FATAL_FAILURE(require_tools());
  const fs::path dir = out_dir("reparent");
  // v7 for 40 s of sim time (in 40 s of wall time: chromium may take 15 s to start under load).
  const fs::path scenario = write_text(dir / "v7_40s.yaml", scenario_text(kSource, "v7", {{"duration: 90 s", "duration: 40 s"}}));
  const fs::path events = dir / "operator.yaml";
  Child run({(kBin / "wingman").string(), "run", scenario.string(), "--out", (dir / "run").string(), "--domain",
             "37", "--plain", "--clock", "realtime", "--http", "127.0.0.1:0", "--http-keep", "--http-control",
             "--write-events", events.string()},
            dir / "run.log");
  const std::string control = run.wait_line("live control: on; token ", 90s);
  ASSERT_FALSE(control.empty()) << run.log();
  const auto t0 = control.find("token ") + 6;
  const std::string token = control.substr(t0, control.find(' ', t0) - t0);
  ASSERT_EQ(token.size(), 32u) << control;
  const auto l0 = control.find("http://");
  const std::string link = control.substr(l0, control.find(' ', l0) - l0);  // ...#token=...
  const std::string base = link.substr(0, link.find('#'));
  const auto port = static_cast<std::uint16_t>(std::stoi(base.substr(base.rfind(':') + 1)));
  ASSERT_FALSE(run.wait_line(" ready after ", 120s).empty()) << run.log();  // running

  // Bad requests: a 4xx each, nothing sent (the run's log would say "operator: ...").
  const std::string bearer = "Bearer " + token;
  EXPECT_EQ(request(port, http::verb::post, "/api/switch", R"({"uav": "left3", "to": "left1"})").status, 401);
  EXPECT_EQ(request(port, http::verb::post, "/api/switch", R"({"uav": "left3", "to": "left1"})", "Bearer " + std::string(32, '0')).status, 403);
  EXPECT_EQ(request(port, http::verb::post, "/api/switch", R"({"uav": "left3", "to": )", bearer).status, 400);
  auto r = request(port, http::verb::post, "/api/switch", R"({"uav": "ghost", "to": "left1"})", bearer);
  EXPECT_EQ(r.status, 404) << r.body;
  // (Until the monitor's loop has taken over from its start, 409 says "not running".)
  for (const auto end = std::chrono::steady_clock::now() + 30s; std::chrono::steady_clock::now() < end;
       std::this_thread::sleep_for(50ms)) {
    r = request(port, http::verb::post, "/api/switch", R"({"uav": "left1", "to": "left3"})", bearer);
    if (r.body.find("is not running") == std::string::npos) break;
  }
  EXPECT_EQ(r.status, 409) << r.body;
  EXPECT_NE(r.body.find("would make a cycle (left3 follows left1)"), std::string::npos) << r.body;
  EXPECT_EQ(run.log().find("operator: "), std::string::npos) << run.log();

  // The page: a cycle refused before sending, then left3 onto left1 (its grandparent).
  Child page({WINGMAN_NODE, (kSource / "tests/web/reparent_check.js").string(), link, dir.string(), "120",
              WINGMAN_CHROMIUM},
             dir / "page.log");
  ASSERT_EQ(page.wait(150s), 0) << page.log() << "\n" << run.log();
  json p;
  {
    std::istringstream lines(page.log());
    for (std::string l; std::getline(lines, l);)
      if (!l.empty() && l[0] == '{') p = json::parse(l);
  }
  ASSERT_TRUE(p.is_object()) << page.log();
  EXPECT_EQ(p["console"].size(), 0u) << p["console"].dump(1);
  EXPECT_EQ(p["cycle"], "refused: switching left1 to left3 would make a cycle (left3 follows left1)");
  EXPECT_EQ(p["posts_after_cycle"], 0);  // nothing sent for the cycle
  ASSERT_TRUE(p["sent"].is_object()) << p.dump(1);
  const std::int64_t step = p["sent"]["step"].get<std::int64_t>();
  EXPECT_EQ(p["event"]["kind"], "switch");
  EXPECT_EQ(p["event"]["uav"], "left3");
  EXPECT_EQ(p["event"]["from"], "left2");
  EXPECT_EQ(p["event"]["to"], "left1");
  EXPECT_EQ(p["event"]["detail"], "operator");
  EXPECT_EQ(p["leader"], "left1");  // the snapshot's, drawn:
  EXPECT_TRUE(p["live_link"].get<bool>());
  EXPECT_TRUE(p["nominal_faint"].get<bool>());
  EXPECT_TRUE(fs::exists(dir / "reparent.png"));

  ASSERT_FALSE(run.wait_line("serving ", 120s).empty()) << run.log();  // the run has ended
  const int code = run.interrupt(30s);
  EXPECT_TRUE(code == 0 || code == 1) << code << "\n" << run.log();
  const json summary = json::parse(read(dir / "run/summary.json"));
  const auto sw = switches(summary);
  ASSERT_EQ(sw.size(), 1u) << summary["events"].dump(1);
  // Taken at the step the monitor chose (1 s ahead): every agent had it in time.
  EXPECT_EQ(sw[0], std::to_string(step) + " left3 left2->left1 operator");
  for (const auto& a : summary["agents"]) {
    if (a["id"] == "left3") {
      EXPECT_EQ(a["final_leader"], "left1");
    }
  }
  const std::string written = read(events);
  EXPECT_NE(written.find("switch: left3, to: left1, by: operator}"), std::string::npos) << written;

  // The replay: the same switches at the same steps, so the same leader at every step.
  const auto sim = wingman::util::run_process({(kBin / "wingman").string(), "sim", scenario.string(), "--events",
                                               events.string(), "--out", (dir / "sim").string()},
                                              "", 300s);
  ASSERT_TRUE(sim.exit_code == 0 || sim.exit_code == 1) << sim.err;
  const json replay = json::parse(read(dir / "sim/summary.json"));
  EXPECT_EQ(switches(replay), sw) << replay["events"].dump(1);
  for (const auto& a : replay["agents"])
    for (const auto& b : summary["agents"]) {
      if (a["id"] == b["id"]) {
        EXPECT_EQ(a["final_leader"], b["final_leader"]) << a["id"];
      }
    }
}

}  // namespace
