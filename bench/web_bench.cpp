// wingman_web_bench: what the monitor's live server spends per snapshot (LiveServer::update):
// the dashboard's JSON and the Foxglove channels, at 200 and 500 UAVs, in CPU time, which load
// does not move much (docs/performance.md#dashboard-cost). Writes a scenario and its topology to
// a temporary folder, nothing else.
//
//   Nlohmann            every UAV's object through nlohmann::json (what the server did for every
//                       snapshot, with or without a client: the reference)
//   Json/N/every        detail::SnapshotJson with one UAV in `every` different from the previous
//                       snapshot (1: lockstep; 4: realtime at 200 UAVs, records every 400 ms
//                       against snapshots every 100 ms; 10: realtime at 500, records every 1 s)
//   BroadcastNoClient   LiveServer's work for a snapshot with nobody connected
//   FoxgloveAll/One     the Foxglove payloads of every channel (what any Foxglove client cost
//                       before) against the one channel a client subscribed to
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "live_server_impl.h"
#include "snapshot_json.h"
#include "wingman/scenario/scenario.h"
#include "wingman/topology/generate.h"

namespace {
namespace fs = std::filesystem;
using wingman::web::Snapshot;
using wingman::web::UavSnapshot;

const wingman::scenario::Scenario& tree(std::size_t n) {
  static std::map<std::size_t, wingman::scenario::Scenario> cache;
  if (auto it = cache.find(n); it != cache.end()) return it->second;
  const fs::path dir = fs::temp_directory_path() / ("wingman_web_bench_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  wingman::topology::GenerateOptions g;
  g.shape = wingman::topology::Shape::kTree;
  g.n = n;
  const std::string dot = "tree" + std::to_string(n) + ".dot";
  std::ofstream(dir / dot) << wingman::topology::generate_dot(g);
  const std::string yaml = "name: tree" + std::to_string(n) + "\ntopology: " + dot +
                           "\ntime: {dt: 1 ms, duration: 10 s, record_interval: 10 ms}\n"
                           "defaults: {airframe: silver_fox, controller: mrac}\n"
                           "uavs:\n  lead: {command: {longitudinal: [4 deg, 0.05], lateral: [-1 deg, -1 deg]}}\n"
                           "  \"*\": {initial_state: {longitudinal: [1 m/s, 1 deg, 0 deg/s, -1 deg], "
                           "lateral: [0.5 deg, 1 deg/s, 0 deg/s]}}\n";
  auto s = wingman::scenario::parse_scenario(yaml, (dir / "s.yaml").string());
  fs::remove_all(dir);
  return cache.emplace(n, std::move(s)).first->second;
}

/// A running snapshot at `step`; UAV i's values change with step when i % every == 0.
Snapshot snapshot(const wingman::scenario::Scenario& s, std::int64_t step, int every) {
  Snapshot sn;
  sn.status = "running";
  sn.mode = "realtime";
  sn.step = step;
  sn.steps = s.steps;
  sn.t = static_cast<double>(step) * s.dt;
  sn.wall_s = sn.t * 1.01;
  sn.rtf = 0.99;
  for (std::size_t i = 0; i < s.formation.size(); ++i) {
    UavSnapshot u;
    u.id = s.formation.uav(i).id;
    u.leader = s.formation.uav(i).leader ? s.formation.uav(*s.formation.uav(i).leader).id : "";
    u.status = "running";
    u.has_data = true;
    const double k = i % static_cast<std::size_t>(every) == 0 ? static_cast<double>(step) : 0.0;
    const auto d = [](std::size_t v) { return static_cast<double>(v); };
    for (std::size_t j = 0; j < s.state_names.size(); ++j) u.x.push_back(0.0123456789 * (k + 1) * d(j + 1) + 1e-3 * d(i));
    for (std::size_t j = 0; j < s.input_names.size(); ++j) u.u.push_back(0.51234567 + 1e-4 * k);
    for (std::size_t j = 0; j < s.channel_names.size(); ++j) u.gain_norm.push_back(1.2345678 + 1e-5 * k);
    if (!u.leader.empty()) {
      for (std::size_t j = 0; j < s.state_names.size(); ++j) u.error.push_back(1.23456e-3 / (k + d(j + 1)));
      u.error_norm = 2.3456789e-3 / (k + 1);
    }
    sn.uavs.push_back(std::move(u));
  }
  return sn;
}

/// The reference: the dashboard's JSON through nlohmann::json, every UAV every time.
std::string nlohmann_json(const Snapshot& sn) {
  using json = nlohmann::json;
  json uavs = json::array();
  for (const auto& u : sn.uavs) {
    json j = {{"id", u.id}, {"leader", u.leader}, {"status", u.status}, {"has_data", u.has_data}};
    if (u.has_data) {
      j["x"] = u.x;
      j["u"] = u.u;
      j["g"] = u.gain_norm;
      if (!u.error.empty()) {
        j["e"] = u.error;
        j["en"] = u.error_norm;
        j["c"] = u.converged;
      }
    }
    uavs.push_back(std::move(j));
  }
  return json{{"type", "snapshot"}, {"status", sn.status}, {"mode", sn.mode}, {"step", sn.step},
              {"steps", sn.steps},  {"t", sn.t},           {"wall_s", sn.wall_s}, {"rtf", sn.rtf},
              {"keep_serving", false}, {"uavs", uavs}}
      .dump(-1, ' ', false, json::error_handler_t::replace);
}

void Nlohmann(benchmark::State& st) {
  const auto& s = tree(static_cast<std::size_t>(st.range(0)));
  std::int64_t k = 0;
  for (auto _ : st) {
    st.PauseTiming();
    const Snapshot sn = snapshot(s, ++k, 1);
    st.ResumeTiming();
    benchmark::DoNotOptimize(nlohmann_json(sn));
  }
}
BENCHMARK(Nlohmann)->Arg(200)->Arg(500)->Unit(benchmark::kMillisecond);

void Json(benchmark::State& st) {
  const auto& s = tree(static_cast<std::size_t>(st.range(0)));
  wingman::web::detail::SnapshotJson w;
  w.write(snapshot(s, 0, 1), false);
  std::int64_t k = 0;
  for (auto _ : st) {
    st.PauseTiming();
    const Snapshot sn = snapshot(s, ++k, static_cast<int>(st.range(1)));
    st.ResumeTiming();
    benchmark::DoNotOptimize(w.write(sn, false).size());
  }
  st.counters["rewritten"] = static_cast<double>(w.rewritten());
}
BENCHMARK(Json)->Args({200, 1})->Args({200, 4})->Args({500, 1})->Args({500, 10})
    ->Unit(benchmark::kMillisecond);

wingman::web::LiveServer::Impl& server(std::size_t n) {
  static std::map<std::size_t, std::unique_ptr<wingman::web::LiveServer::Impl>> cache;
  auto& p = cache[n];
  if (!p) p = std::make_unique<wingman::web::LiveServer::Impl>(tree(n), wingman::web::Options{});
  return *p;
}

void BroadcastNoClient(benchmark::State& st) {
  auto& srv = server(static_cast<std::size_t>(st.range(0)));
  std::int64_t k = 0;
  for (auto _ : st) {
    st.PauseTiming();
    Snapshot sn = snapshot(srv.s, ++k, 1);
    st.ResumeTiming();
    srv.broadcast_snapshot(std::move(sn));
  }
}
BENCHMARK(BroadcastNoClient)->Arg(200)->Arg(500)->Unit(benchmark::kMicrosecond);

void Foxglove(benchmark::State& st, bool all) {
  auto& srv = server(static_cast<std::size_t>(st.range(0)));
  std::int64_t k = 0;
  for (auto _ : st) {
    st.PauseTiming();
    srv.broadcast_snapshot(snapshot(srv.s, ++k, 1));
    st.ResumeTiming();
    if (all)
      for (std::size_t c = 0; c < srv.channel_latest.size(); ++c) srv.ensure_channel(c);
    else
      srv.ensure_channel(1);
  }
}
void FoxgloveAll(benchmark::State& st) { Foxglove(st, true); }
void FoxgloveOne(benchmark::State& st) { Foxglove(st, false); }
BENCHMARK(FoxgloveAll)->Arg(200)->Arg(500)->Unit(benchmark::kMillisecond);
BENCHMARK(FoxgloveOne)->Arg(200)->Arg(500)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
