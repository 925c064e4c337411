// tests/web_test.cpp: the monitor's web server (web/), with real clients.
//
// WebServer.*: the server in this process (web::LiveServer on the tree15 formation) against raw
// TCP and WebSocket clients: bad requests get 4xx, a client that never reads and a client that
// floods are disconnected while update() keeps returning and a good client still gets the last
// snapshot, a thousand connects and disconnects leave it serving.
// WebRun.*: real runs. A real Foxglove client (@foxglove/ws-protocol in Node) against `wingman
// run --http`, compared with trajectory.csv; the dashboard in headless Chromium (puppeteer-core)
// while a 15-UAV formation converges, and opened after a finished run (the error history and
// the events against summary.json). Node, its packages (npm ci at build time) and chromium
// are needed: without them these tests fail, never skip. Own DDS domains 61-62 and 68.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "test_support.h"
#include "web_support.h"
#include "wingman/scenario/scenario.h"
#include "wingman/util/process.h"
#include "wingman/web/live_server.h"

namespace {

namespace fs = std::filesystem;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using json = nlohmann::json;
using namespace std::chrono_literals;
using wingman::testing::read;
using wingman::testing::wait_or_kill;

using wingman::testing::web::Child;
using wingman::testing::web::Chromium;
using wingman::testing::web::kBin;
using wingman::testing::web::kNodeModules;
using wingman::testing::web::kSource;
using wingman::testing::web::out_dir;
using wingman::testing::web::request;
using wingman::testing::web::require_tools;

// ---------------------------------------------------------------------------------------------
// Raw clients for the in-process server.

/// Sends `raw` on a fresh connection and returns the status code of the answer (0: none).
int raw_status(std::uint16_t port, const std::string& raw) {
  net::io_context ioc;
  beast::tcp_stream s(ioc);
  s.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  s.expires_after(10s);
  net::write(s, net::buffer(raw));
  beast::flat_buffer b;
  http::response<http::string_body> res;
  beast::error_code ec;
  http::read(s, b, res, ec);
  return ec && ec != http::error::end_of_stream ? 0 : static_cast<int>(res.result_int());
}

wingman::testing::web::Reply get(std::uint16_t port, const std::string& target) {
  return request(port, http::verb::get, target);
}

wingman::web::Snapshot snapshot(const wingman::scenario::Scenario& s, std::int64_t step) {
  wingman::web::Snapshot sn;
  sn.status = "running";
  sn.mode = "lockstep";
  sn.step = step;
  sn.steps = s.steps;
  sn.t = static_cast<double>(step) * s.dt;
  for (std::size_t i = 0; i < s.formation.size(); ++i) {
    wingman::web::UavSnapshot u;
    u.id = s.formation.uav(i).id;
    u.leader = s.formation.uav(i).leader ? s.formation.uav(*s.formation.uav(i).leader).id : "";
    u.status = "running";
    u.has_data = true;
    u.x.assign(s.state_names.size(), 0.1 * static_cast<double>(step));
    u.u.assign(s.input_names.size(), 0.5);
    u.gain_norm.assign(s.channel_names.size(), 1.0);
    if (!u.leader.empty()) {
      u.error.assign(s.state_names.size(), 1e-3);
      u.error_norm = 1e-3;
    }
    sn.uavs.push_back(u);
  }
  return sn;
}

/// Waits (bounded) until `pred` holds; polls every millisecond.
template <class Pred>
bool eventually(Pred pred, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

class WebServer : public ::testing::Test {
 protected:
  void SetUp() override { s_ = wingman::scenario::load_scenario((kSource / "scenarios/tree15.yaml").string()); }
  wingman::scenario::Scenario s_;
};

TEST_F(WebServer, ParseListenAcceptsPortsAndAddressesAndRefusesTheRest) {
  using wingman::web::parse_listen;
  EXPECT_EQ(parse_listen("8080", "--http").port, 8080);
  EXPECT_EQ(parse_listen("8080", "--http").address, "127.0.0.1");
  EXPECT_EQ(parse_listen("0.0.0.0:9", "--http").address, "0.0.0.0");
  EXPECT_EQ(parse_listen("[::1]:9", "--http").address, "::1");
  EXPECT_EQ(parse_listen("localhost:0", "--http").address, "127.0.0.1");
  for (const char* bad : {"", "http", "70000", "1.2.3:80", "host.example:80", ":80", "::1:80", "[::1]", "1:2:3"})
    EXPECT_THROW(parse_listen(bad, "--http"), std::invalid_argument) << bad;
  try {
    parse_listen("abc", "--http");
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "--http abc: the port must be a number 0..65535 (0: any free port), as [ADDR:]PORT");
  }
  // A port already taken: a clear error naming it.
  wingman::web::LiveServer a(s_, {});
  wingman::web::Options o;
  o.port = a.port();
  try {
    wingman::web::LiveServer b(s_, o);
    ADD_FAILURE() << "a second server on one port";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot listen on 127.0.0.1:" + std::to_string(a.port())),
              std::string::npos) << e.what();
  }
}

TEST_F(WebServer, ServesThePageTheFormationAndAnswersBadRequestsWith4xx) {
  wingman::web::LiveServer srv(s_, {});
  const auto port = srv.port();
  auto page = get(port, "/");
  EXPECT_EQ(page.status, 200);
  EXPECT_NE(page.body.find("/vendor/uPlot.iife.min.js"), std::string::npos);
  for (const char* asset : {"/app.js", "/format.js", "/style.css", "/vendor/uPlot.iife.min.js", "/vendor/uPlot.min.css",
                            "/vendor/viz-global.js"}) {
    auto r = get(port, asset);
    EXPECT_EQ(r.status, 200) << asset;
    EXPECT_GT(r.body.size(), 1000u) << asset;
  }
  const json f = json::parse(get(port, "/api/formation").body);
  EXPECT_EQ(f["uavs"].size(), 15u);
  EXPECT_EQ(f["states"].size(), s_.state_names.size());
  EXPECT_NE(f["dot"].get<std::string>().find("digraph"), std::string::npos);

  EXPECT_EQ(get(port, "/nope").status, 404);
  EXPECT_EQ(get(port, "/../../etc/passwd").status, 404);
  EXPECT_EQ(raw_status(port, "POST / HTTP/1.1\r\nHost: x\r\nContent-Length: 0\r\n\r\n"), 405);
  EXPECT_EQ(raw_status(port, "GET / HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(20000, 'a') + "\r\n\r\n"), 431);
  EXPECT_EQ(raw_status(port, "POST / HTTP/1.1\r\nHost: x\r\nContent-Length: 100000\r\n\r\n" + std::string(4096, 'b')), 413);
  EXPECT_EQ(raw_status(port, "THIS IS NOT HTTP\r\n\r\n"), 400);
  EXPECT_EQ(raw_status(port, "GET /elsewhere HTTP/1.1\r\nHost: x\r\nConnection: Upgrade\r\nUpgrade: websocket\r\n"
                             "Sec-WebSocket-Version: 13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n\r\n"),
            400);
  EXPECT_GE(srv.stats().bad_requests, 7u);
  EXPECT_EQ(get(port, "/api/snapshot").status, 200);  // still serving
}

TEST_F(WebServer, TheErrorHistoryIsStrideDecimatedBoundedAndKeepsTheFirstAndTheNewestPoint) {
  wingman::web::LiveServer srv(s_, {});
  const std::size_t followers = s_.formation.size() - 1;
  auto history = [&] { return json::parse(get(srv.port(), "/api/history").body); };
  json h = history();
  EXPECT_EQ(h["type"], "history");
  EXPECT_EQ(h["ids"].size(), followers);
  EXPECT_EQ(h["t"].size(), 0u);
  // 12001 recorded steps (tree15: 120 s every 10 ms); follower j's error is j + t, follower 0
  // has no sample at step 0.
  const std::size_t calls = 12001;
  for (std::size_t k = 0; k < calls; ++k) {
    std::vector<double> e(followers);
    for (std::size_t j = 0; j < followers; ++j) e[j] = static_cast<double>(j) + 0.01 * static_cast<double>(k);
    if (k == 0) e[0] = std::nan("");
    srv.history(0.01 * static_cast<double>(k), e);
  }
  h = history();
  const auto& t = h["t"];
  EXPECT_EQ(h["stride"].get<std::size_t>(), 8u);  // 12001 / 4 > 2000 >= 12001 / 8
  EXPECT_EQ(t.size(), 1501u);                     // calls 0, 8, ..., 12000
  EXPECT_LE(t.size(), wingman::web::kHistoryPoints + 1);
  EXPECT_EQ(t.front().get<double>(), 0.0);
  EXPECT_EQ(t.back().get<double>(), 0.01 * 12000);
  EXPECT_EQ(t[1].get<double>(), 0.01 * 8);
  ASSERT_EQ(h["e"].size(), followers);
  EXPECT_TRUE(h["e"][0][0].is_null());  // NaN
  EXPECT_EQ(h["e"][3][1].get<double>(), 3.08);
  EXPECT_EQ(h["e"][3].back().get<double>(), 123.0);
  // One more call, not on the stride: kept as the newest point.
  srv.history(0.01 * 12001, std::vector<double>(followers, 5e-7));
  h = history();
  EXPECT_EQ(h["t"].size(), 1502u);
  EXPECT_EQ(h["t"].back().get<double>(), 0.01 * 12001);
  EXPECT_EQ(h["e"][2].back().get<double>(), 5e-7);
}

// A snapshot is written as JSON only when someone asks for it, and then shows every UAV as the
// newest update() has it: the UAVs that changed with their new values, the others as before.
TEST_F(WebServer, SnapshotsAreWrittenOnlyWhenAskedForAndShowEveryUavOfTheNewestUpdate) {
  wingman::web::LiveServer srv(s_, {});
  for (std::uint64_t k = 1; k <= 5; ++k) {  // one at a time: a newer one replaces one not sent
    srv.update(snapshot(s_, static_cast<std::int64_t>(k)));
    ASSERT_TRUE(eventually([&] { return srv.stats().updates_sent == k; }, 10s));
  }
  EXPECT_EQ(srv.stats().snapshots_written, 0u);  // nobody connected: no JSON
  json j = json::parse(get(srv.port(), "/api/snapshot").body);
  EXPECT_EQ(srv.stats().snapshots_written, 1u);
  EXPECT_EQ(j["type"], "snapshot");
  EXPECT_EQ(j["step"], 5);
  ASSERT_EQ(j["uavs"].size(), s_.formation.size());
  EXPECT_EQ(j["uavs"][3]["x"][0].get<double>(), 0.1 * 5);
  json again = json::parse(get(srv.port(), "/api/snapshot").body);
  EXPECT_EQ(again, j);  // the same snapshot: written once
  EXPECT_EQ(srv.stats().snapshots_written, 1u);
  // Step 6 changes UAV 3 only (its state, its status and its error); step 7 changes nothing.
  auto sn = snapshot(s_, 5);
  sn.step = 6;
  sn.uavs[3].x[1] = -2.5;
  sn.uavs[3].status = "done";
  sn.uavs[3].error.assign(s_.state_names.size(), std::nan(""));
  sn.uavs[3].converged = true;
  srv.update(sn);
  ASSERT_TRUE(eventually([&] { return srv.stats().updates_sent == 6; }, 10s));
  j = json::parse(get(srv.port(), "/api/snapshot").body);
  EXPECT_EQ(j["step"], 6);
  EXPECT_EQ(j["uavs"][3]["x"][1].get<double>(), -2.5);
  EXPECT_EQ(j["uavs"][3]["status"], "done");
  EXPECT_TRUE(j["uavs"][3]["e"][0].is_null());  // NaN
  EXPECT_EQ(j["uavs"][3]["c"], true);
  EXPECT_EQ(j["uavs"][4], again["uavs"][4]);
  const auto lead = s_.formation.lead();
  EXPECT_EQ(j["uavs"][lead]["leader"], "");
  EXPECT_FALSE(j["uavs"][lead].contains("e"));
  sn.step = 7;
  sn.uavs[3].has_data = false;
  srv.update(sn);
  ASSERT_TRUE(eventually([&] { return srv.stats().updates_sent == 7; }, 10s));
  j = json::parse(get(srv.port(), "/api/snapshot").body);
  EXPECT_EQ(j["step"], 7);
  EXPECT_EQ(j["uavs"][3]["has_data"], false);
  EXPECT_FALSE(j["uavs"][3].contains("x"));
  EXPECT_EQ(srv.stats().snapshots_written, 3u);
}

TEST_F(WebServer, ClientsThatNeverReadOrFloodAreDroppedAndUpdatesKeepFlowing) {
  wingman::web::Options o;
  o.max_queue_bytes = 256 << 10;
  wingman::web::LiveServer srv(s_, o);
  const auto port = srv.port();
  const auto ep = tcp::endpoint(net::ip::make_address("127.0.0.1"), port);

  // Never reads: a tiny receive buffer, the handshake, then silence.
  net::io_context ioc;
  websocket::stream<tcp::socket> sleeper(ioc);
  sleeper.next_layer().open(tcp::v4());
  sleeper.next_layer().set_option(net::socket_base::receive_buffer_size(4096));
  sleeper.next_layer().connect(ep);
  sleeper.handshake("127.0.0.1", "/ws");

  // Floods: a Foxglove client sending messages as fast as it can, never reading.
  std::atomic<bool> flood_ended{false};
  std::thread flooder([&] {
    net::io_context c;
    websocket::stream<tcp::socket> ws(c);
    ws.next_layer().connect(ep);
    ws.set_option(websocket::stream_base::decorator(
        [](websocket::request_type& r) { r.set(http::field::sec_websocket_protocol, "foxglove.websocket.v1"); }));
    ws.handshake("127.0.0.1", "/");
    beast::error_code ec;
    const std::string msg = R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})";
    for (int i = 0; i < 200000 && !ec; ++i) ws.write(net::buffer(msg), ec);
    flood_ended = true;
  });

  // A good client reads everything on its own thread.
  std::atomic<std::int64_t> good_step{-2};
  std::thread good([&] {
    net::io_context c;
    websocket::stream<tcp::socket> ws(c);
    ws.next_layer().connect(ep);
    ws.handshake("127.0.0.1", "/ws");
    beast::error_code ec;
    while (!ec) {
      beast::flat_buffer b;
      ws.read(b, ec);
      if (ec) break;
      const json j = json::parse(beast::buffers_to_string(b.data()), nullptr, false);
      if (j.is_object() && j.value("type", "") == "snapshot") good_step = j["step"].get<std::int64_t>();
      if (good_step == 1999) break;
    }
  });

  // 2000 updates, each waited for until serialized: the sleeper's queue overflows.
  for (std::int64_t k = 0; k < 2000; ++k) {
    const auto before = srv.stats().updates_sent;
    srv.update(snapshot(s_, k));
    ASSERT_TRUE(eventually([&] { return srv.stats().updates_sent > before; }, 10s)) << "update " << k;
  }
  srv.finish(5s);
  good.join();
  EXPECT_EQ(good_step, 1999);
  EXPECT_TRUE(eventually([&] { return flood_ended.load(); }, 60s)) << "the flooder was never cut off";
  flooder.join();
  EXPECT_GE(srv.stats().dropped, 2u) << "the sleeper and the flooder";
  // The sleeper finds its connection closed once it reads.
  beast::error_code ec;
  for (int i = 0; i < 100000 && !ec; ++i) {
    beast::flat_buffer b;
    sleeper.read(b, ec);
  }
  EXPECT_TRUE(ec);
  EXPECT_EQ(get(port, "/api/snapshot").status, 200);
}

TEST_F(WebServer, AThousandConnectsAndDisconnectsAndTooManyClientsLeaveItServing) {
  wingman::web::Options o;
  o.max_clients = 32;
  wingman::web::LiveServer srv(s_, o);
  const auto ep = tcp::endpoint(net::ip::make_address("127.0.0.1"), srv.port());
  net::io_context ioc;
  for (int i = 0; i < 1000; ++i) {
    tcp::socket s(ioc);
    s.connect(ep);
    if (i % 3 == 1) net::write(s, net::buffer(std::string("GET / HT")));  // half a request
    if (i % 3 == 2) {  // an abortive close (RST)
      s.set_option(net::socket_base::linger(true, 0));
    }
    s.close();
  }
  // Idle connections over the limit are closed at once; the others stay until they time out.
  std::vector<tcp::socket> idle;
  for (int i = 0; i < 40; ++i) {
    idle.emplace_back(ioc);
    idle.back().connect(ep);
  }
  EXPECT_TRUE(eventually([&] { return srv.stats().refused >= 8; }, 10s)) << srv.stats().refused;
  idle.clear();
  EXPECT_TRUE(eventually([&] { return srv.stats().open == 0; }, 10s)) << srv.stats().open;
  EXPECT_EQ(srv.stats().connections, 1040u);
  EXPECT_EQ(get(srv.port(), "/").status, 200);
}

// ---------------------------------------------------------------------------------------------
// The options, through the launchers.

TEST(WebCli, BadHttpOptionsAreRefusedBeforeAnythingStartsAndComposePublishesThePort) {
  using wingman::util::run_process;
  const std::string wingman = (kBin / "wingman").string();
  const std::string paper = (kSource / "scenarios/paper.yaml").string();
  const fs::path dir = out_dir("cli");
  auto r = run_process({wingman, "run", paper, "--out", (dir / "bad").string(), "--http", "nope"}, "", 60s);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--http nope: the port must be a number"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "bad/logs")) << "nothing may start";
  r = run_process({wingman, "run", paper, "--out", (dir / "bad").string(), "--http-keep"}, "", 60s);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--http-keep needs --http"), std::string::npos) << r.err;
  r = run_process({(kBin / "wingman-monitor").string(), "--scenario", paper, "--http", "300.1.1.1:80"}, "", 60s);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("is not an IP address"), std::string::npos) << r.err;

  const fs::path compose = dir / "compose.yml";
  r = run_process({wingman, "compose", paper, "-o", compose.string(), "--out", (dir / "rec").string(),
                   "--http", "8765", "--http-keep"}, "", 60s);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string y = read(compose);
  EXPECT_NE(y.find(R"("--http", "0.0.0.0:8765", "--http-keep"])"), std::string::npos) << y;
  EXPECT_NE(y.find("    ports:\n      - \"127.0.0.1:8765:8765\"\n"), std::string::npos) << y;
  r = run_process({wingman, "compose", paper, "-o", compose.string(), "--http", "0"}, "", 60s);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("a compose file needs a fixed port"), std::string::npos) << r.err;
}

// ---------------------------------------------------------------------------------------------
// Real runs.

/// "http://127.0.0.1:PORT/" from the monitor's "dashboard: URL ..." line.
std::string url_in(const std::string& line) {
  const auto at = line.find("http://");
  if (at == std::string::npos) return "";
  return line.substr(at, line.find(' ', at) - at);
}

/// trajectory.csv: the last row of each UAV, as numbers by column name.
std::map<std::string, std::map<std::string, double>> last_rows(const fs::path& csv) {
  std::istringstream in(read(csv));
  std::string header;
  std::getline(in, header);
  std::vector<std::string> cols;
  std::stringstream hs(header);
  for (std::string c; std::getline(hs, c, ',');) cols.push_back(c);
  std::map<std::string, std::map<std::string, double>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) f.push_back(c);
    if (f.size() != cols.size()) continue;
    auto& r = rows[f[1]];
    for (std::size_t k = 0; k < cols.size(); ++k) {
      if (k == 1) continue;
      double v = 0;
      std::from_chars(f[k].data(), f[k].data() + f[k].size(), v);
      r[cols[k]] = v;
    }
  }
  return rows;
}

TEST(WebRun, AFoxgloveClientGetsEveryUavsChannelAndTheLastStepOfTrajectoryCsv) {
  ASSERT_NO_FATAL_FAILURE(require_tools({"@foxglove/ws-protocol", "ws"}, Chromium::kNotNeeded));
  const fs::path dir = out_dir("foxglove");
  const auto s = wingman::scenario::load_scenario((kSource / "scenarios/v7.yaml").string());
  Child run({(kBin / "wingman").string(), "run", (kSource / "scenarios/v7.yaml").string(), "--out",
             (dir / "run").string(), "--domain", "61", "--plain", "--http", "127.0.0.1:0", "--http-keep"},
            dir / "run.log");
  const std::string url = url_in(run.wait_line("dashboard: http://", 60s));
  ASSERT_FALSE(url.empty()) << run.log();
  Child client({WINGMAN_NODE, (kSource / "tests/web/foxglove_client.js").string(), "ws://" + url.substr(7), "120"},
               dir / "client.log");
  ASSERT_EQ(client.wait(150s), 0) << client.log() << "\n" << run.log();
  ASSERT_FALSE(run.wait_line("wrote ", 60s).empty()) << run.log();
  ASSERT_FALSE(run.wait_line("serving ", 10s).empty()) << run.log();

  std::istringstream lines(client.log());
  json r;
  for (std::string l; std::getline(lines, l);)
    if (!l.empty() && l[0] == '{') r = json::parse(l);
  ASSERT_TRUE(r.is_object()) << client.log();
  std::set<std::string> topics;
  for (const auto& c : r["channels"]) {
    topics.insert(c["topic"].get<std::string>());
    EXPECT_EQ(c["encoding"], "json");
    EXPECT_EQ(c["schemaEncoding"], "jsonschema");
    EXPECT_TRUE(json::parse(c["schema"].get<std::string>())["properties"].is_object());
  }
  std::set<std::string> expected = {"formation"};
  for (std::size_t i = 0; i < s.formation.size(); ++i) expected.insert(s.formation.uav(i).id);
  EXPECT_EQ(topics, expected);

  const auto rows = last_rows(dir / "run/trajectory.csv");
  ASSERT_EQ(rows.size(), s.formation.size());
  for (std::size_t i = 0; i < s.formation.size(); ++i) {
    const auto& u = s.formation.uav(i);
    const json& m = r["last"][u.id];
    const auto& row = rows.at(u.id);
    EXPECT_EQ(m["step"].get<std::int64_t>(), s.steps) << u.id;
    EXPECT_EQ(m["t"].get<double>(), row.at("t")) << u.id;
    EXPECT_EQ(r["timestamps"][u.id].get<std::string>(),
              std::to_string(std::llround(row.at("t") * 1e9))) << u.id;
    for (const auto& n : s.state_names) EXPECT_EQ(m["state"][n].get<double>(), row.at(n)) << u.id << " " << n;
    for (const auto& n : s.input_names) EXPECT_EQ(m["input"][n].get<double>(), row.at(n)) << u.id << " " << n;
    if (!u.leader) continue;
    const auto& lead_row = rows.at(s.formation.uav(*u.leader).id);
    EXPECT_EQ(m["leader"], s.formation.uav(*u.leader).id);
    for (const auto& n : s.state_names)
      EXPECT_EQ(m["error"][n].get<double>(), row.at(n) - lead_row.at(n)) << u.id << " error " << n;
  }
  const json& f = r["last"]["formation"];
  EXPECT_EQ(f["steps"].get<std::int64_t>(), s.steps);
  EXPECT_GE(f["edges"].size(), s.formation.size() - 1);
  EXPECT_EQ(run.interrupt(30s), 0) << run.log();  // converged; Ctrl-C ends the serving
}

TEST(WebRun, TheDashboardInHeadlessChromiumShowsEveryUavAndItsColoursChange) {
  ASSERT_NO_FATAL_FAILURE(require_tools());
  const fs::path dir = out_dir("dashboard");
  const fs::path scenario = kSource / "scenarios/tree15.yaml";
  const auto s = wingman::scenario::load_scenario(scenario.string());
  const std::vector<std::string> common = {"--scenario", scenario.string(), "--domain", "62", "--run", "web-dashboard"};
  // The monitor first (it waits for the agents), then the page, then the agents: the page sees
  // the run from its first step.
  std::vector<std::string> margs = {(kBin / "wingman-monitor").string()};
  margs.insert(margs.end(), common.begin(), common.end());
  margs.insert(margs.end(), {"--out", (dir / "run").string(), "--plain", "--http", "127.0.0.1:0", "--http-keep",
                             "--participant-id", "1"});
  Child monitor(margs, dir / "monitor.log");
  const std::string url = url_in(monitor.wait_line("dashboard: http://", 60s));
  ASSERT_FALSE(url.empty()) << monitor.log();
  Child page({WINGMAN_NODE, (kSource / "tests/web/dashboard_check.js").string(), url, dir.string(), "240", WINGMAN_CHROMIUM},
             dir / "page.log");
  ASSERT_FALSE(page.wait_line("READY", 90s).empty()) << page.log();
  std::vector<std::unique_ptr<Child>> agents;
  int id = 2;
  for (std::size_t i = 0; i < s.formation.size(); ++i) {
    std::vector<std::string> a = {(kBin / "wingman-agent").string()};
    a.insert(a.end(), common.begin(), common.end());
    a.insert(a.end(), {"--uav", s.formation.uav(i).id, "--participant-id", std::to_string(id++)});
    agents.push_back(std::make_unique<Child>(a, dir / (s.formation.uav(i).id + ".log")));
  }
  ASSERT_EQ(page.wait(300s), 0) << page.log() << "\n" << monitor.log();
  for (auto& a : agents) EXPECT_EQ(a->wait(60s), 0);
  std::istringstream lines(page.log());
  json r;
  for (std::string l; std::getline(lines, l);)
    if (!l.empty() && l[0] == '{') r = json::parse(l);
  ASSERT_TRUE(r.is_object()) << page.log();
  EXPECT_EQ(r["console"].size(), 0u) << r["console"].dump(1);
  EXPECT_EQ(r["status"], "completed");
  std::set<std::string> nodes, expected;
  for (const auto& n : r["nodes"]) nodes.insert(n.get<std::string>());
  for (std::size_t i = 0; i < s.formation.size(); ++i) expected.insert(s.formation.uav(i).id);
  EXPECT_EQ(nodes, expected);
  const json summary = json::parse(read(dir / "run/summary.json"));
  ASSERT_TRUE(summary["converged"].get<bool>());
  for (std::size_t i = 0; i < s.formation.size(); ++i) {
    const auto& u = s.formation.uav(i);
    if (!u.leader) continue;
    const auto& seen = r["colours"][u.id];
    EXPECT_GE(seen.size(), 2u) << u.id << ": " << seen.dump();  // e.g. red, orange, green
    EXPECT_NE(seen[0], "#9be39b") << u.id << " started within tolerance";
    EXPECT_EQ(r["final"][u.id], "#9be39b") << u.id << " (green: within tolerance at the end)";
  }
  EXPECT_GT(r["snapshots"].get<int>(), 2);
  EXPECT_TRUE(fs::exists(dir / "dashboard.png"));
  EXPECT_GT(fs::file_size(dir / "dashboard.png"), 10000u);
  EXPECT_EQ(monitor.interrupt(30s), 0) << monitor.log();
}

/// The dashboard_check.js result line of `page`.
json page_result(const Child& page) {
  std::istringstream lines(page.log());
  json r;
  for (std::string l; std::getline(lines, l);)
    if (!l.empty() && l[0] == '{') r = json::parse(l);
  return r;
}

TEST(WebRun, APageOpenedAfterTheRunShowsTheWholeErrorHistoryAndTheEventsAtTheirOwnTimes) {
  ASSERT_NO_FATAL_FAILURE(require_tools());
  const fs::path dir = out_dir("late_page");
  const fs::path scenario = kSource / "scenarios/v7_switch.yaml";  // switches, a cut, a restore
  const auto s = wingman::scenario::load_scenario(scenario.string());
  Child run({(kBin / "wingman").string(), "run", scenario.string(), "--out", (dir / "run").string(),
             "--domain", "68", "--plain", "--http", "127.0.0.1:0", "--http-keep"},
            dir / "run.log");
  const std::string url = url_in(run.wait_line("dashboard: http://", 60s));
  ASSERT_FALSE(url.empty()) << run.log();
  ASSERT_FALSE(run.wait_line("serving ", 180s).empty()) << run.log();  // the run has ended
  Child page({WINGMAN_NODE, (kSource / "tests/web/dashboard_check.js").string(), url, dir.string(), "120", WINGMAN_CHROMIUM},
             dir / "page.log");
  ASSERT_EQ(page.wait(150s), 0) << page.log() << "\n" << run.log();
  const json r = page_result(page);
  ASSERT_TRUE(r.is_object()) << page.log();
  EXPECT_EQ(r["console"].size(), 0u) << r["console"].dump(1);
  EXPECT_EQ(r["status"], "completed");
  const json summary = json::parse(read(dir / "run/summary.json"));
  ASSERT_TRUE(summary["converged"].get<bool>());

  // The whole run, from the first recorded step to the last, decimated to what the plot shows
  // (9001 recorded steps: every 8th, 1126 points).
  const json& plot = r["plot"];
  const auto points = plot["points"].get<std::size_t>();
  EXPECT_GT(points, 1000u);
  EXPECT_LE(points, wingman::web::kHistoryPoints + 1);
  EXPECT_EQ(plot["first"].get<double>(), 0.0);
  EXPECT_EQ(plot["last"].get<double>(), s.duration);
  ASSERT_EQ(plot["filled"].size(), s.formation.size() - 1);
  for (const auto& n : plot["filled"]) EXPECT_GE(n.get<std::size_t>(), points - 1);  // step 0 may lack a leader sample

  // Every event of summary.json at its exact time, and nothing from a snapshot's.
  const json& ev = r["events"];
  ASSERT_GE(ev.size(), 2u) << ev.dump(1);
  EXPECT_EQ(ev.front()["kind"], "started");
  EXPECT_EQ(ev.front()["t"].get<double>(), 0.0);
  EXPECT_EQ(ev.back()["kind"], "completed");
  EXPECT_EQ(ev.back()["t"].get<double>(), s.duration);
  for (std::size_t k = 1; k < ev.size(); ++k)
    EXPECT_LE(ev[k - 1]["t"].get<double>(), ev[k]["t"].get<double>()) << "listed by time: " << ev.dump(1);
  ASSERT_EQ(summary["events"].size(), 4u);
  for (const auto& e : summary["events"]) {
    const auto hit = std::find_if(ev.begin(), ev.end(), [&](const json& p) {
      return p["kind"] == e["kind"] && p["uav"] == e["uav"] && p["t"].get<double>() == e["t"].get<double>();
    });
    EXPECT_NE(hit, ev.end()) << e.dump() << " missing in " << ev.dump(1);
  }
  // A follower's last tolerance crossing is "converged", on the recorded step where its final
  // stay within tolerance begins as the monitor sees it: at most one record_interval after
  // summary.json's converge_time (the agent's, over every step).
  const double record_interval = static_cast<double>(s.record_every) * s.dt;
  for (const auto& a : summary["agents"]) {
    if (a["leader"].is_null()) continue;
    const std::string id = a["id"].get<std::string>();
    const json* last = nullptr;
    for (const auto& p : ev)
      if (p["uav"] == id && (p["kind"] == "converged" || p["kind"] == "left tolerance")) last = &p;
    ASSERT_NE(last, nullptr) << id << ": " << ev.dump(1);
    EXPECT_EQ((*last)["kind"], "converged") << id;
    EXPECT_LE((*last)["t"].get<double>(), a["converge_time"].get<double>() + record_interval + 1e-9) << id;
  }
  // The list shows the times as the events carry them (fmt, 7 digits): "t = 45.5 s  restored ...".
  bool restored = false;
  for (const auto& line : r["shown"]) restored = restored || line.get<std::string>().rfind("t = 45.5 s  restored right1", 0) == 0;
  EXPECT_TRUE(restored) << r["shown"].dump(1);
  // The real-time factor as a number, every digit kept (fmt(310) is "310", not "31").
  const double rtf = r["rtf"]["value"].get<double>();
  const std::string shown = r["rtf"]["shown"].get<std::string>();
  ASSERT_GT(rtf, 0) << shown;
  EXPECT_NEAR(std::stod(shown) / rtf, 1.0, 0.01) << shown << " for " << rtf;
  EXPECT_EQ(run.interrupt(30s), 0) << run.log();
  // The terminal prints each event once (as it comes), not again after the final table.
  const std::string log = run.log();
  std::size_t lines = 0;
  for (std::size_t at = 0; (at = log.find("event: t = 45.5 s: link lead -> right1 restored", at)) != std::string::npos; ++at)
    ++lines;
  EXPECT_EQ(lines, 1u) << log;
}

}  // namespace
