// wingman_bench: timings of core::UavSim::step and of the whole paper.yaml run in one process.
//
// Every figure comes from scenarios/paper.yaml (the Silver Fox pair of the paper): the step
// benchmarks build one UavSim from the planned configs and feed it a constant leader sample
// (the lead's initial state and commanded input); the run benchmarks call
// sim::run_inprocess with no output folder, so nothing is written and no file I/O is timed.
// Figures, machine and the command that reproduces them:
// docs/performance.md#the-step-function-and-the-in-process-run.
#include <benchmark/benchmark.h>

#include <cstddef>
#include <cstdint>
#include <exception>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "wingman/core/uav.h"
#include "wingman/scenario/scenario.h"
#include "wingman/sim/sim.h"

namespace {

using namespace wingman;

const char* const kPaper = WINGMAN_SOURCE_DIR "/scenarios/paper.yaml";

/// paper.yaml, loaded once (design with SLICOT is not what these benchmarks time).
const scenario::Scenario& paper() {
  static const scenario::Scenario s = scenario::load_scenario(kPaper);
  return s;
}

/// The plan of paper.yaml with every follower flying `kind`, planned once per kind.
const std::vector<scenario::UavPlan>& plans(core::ControllerKind kind) {
  static std::map<core::ControllerKind, std::vector<scenario::UavPlan>> cache;
  auto it = cache.find(kind);
  if (it == cache.end()) it = cache.emplace(kind, scenario::plan_formation(paper(), kind)).first;
  return it->second;
}

/// One UAV's config restricted to its first `channels` channels.
core::UavConfig first_channels(const core::UavConfig& c, std::size_t channels) {
  core::UavConfig r = c;
  r.channels.resize(channels);
  return r;
}

/// A plausible leader sample of step 0 from the lead's config: its initial state and its
/// commanded input at t = 0, channels stacked.
core::Sample leader_sample(const core::UavConfig& lead) {
  Eigen::Index nx = 0, nu = 0;
  for (const auto& ch : lead.channels) {
    nx += ch.A.rows();
    nu += ch.B.cols();
  }
  core::Sample s;
  s.x.resize(nx);
  s.u.resize(nu);
  s.gain_norm.setZero(static_cast<Eigen::Index>(lead.channels.size()));
  Eigen::Index ox = 0, ou = 0;
  for (const auto& ch : lead.channels) {
    s.x.segment(ox, ch.x0.size()) = ch.x0;
    const Eigen::VectorXd u = ch.command(0.0);
    s.u.segment(ou, u.size()) = u;
    ox += ch.x0.size();
    ou += u.size();
  }
  return s;
}

/// Steps one UAV (the wing, or the lead when `kind` is kLead) of paper.yaml with its first
/// `channels` channels; one iteration is one call of UavSim::step. After the scenario's
/// steps + 1 calls (one 60 s run) the UAV is rebuilt, untimed, so that states and gains stay in
/// the range of a real run however many iterations the library chooses.
void step_uav(benchmark::State& state, core::ControllerKind kind, std::size_t channels) {
  try {
    const scenario::Scenario& s = paper();
    const bool lead = kind == core::ControllerKind::kLead;
    // The lead's plan is the same whatever the followers fly.
    const auto& p = plans(lead ? core::ControllerKind::kMrac : kind);
    const auto wing = s.formation.find("wing");
    if (!wing) {
      state.SkipWithError("paper.yaml has no UAV 'wing'");
      return;
    }
    const core::UavConfig lead_config = first_channels(p[s.formation.lead()].config, channels);
    const core::UavConfig config = lead ? lead_config : first_channels(p[*wing].config, channels);
    core::Sample leader = leader_sample(lead_config);
    const core::Sample* leader_ptr = lead ? nullptr : &leader;
    auto uav = std::make_unique<core::UavSim>(config);
    std::int64_t k = 0;
    for (auto _ : state) {
      if (k > s.steps) {
        state.PauseTiming();
        uav = std::make_unique<core::UavSim>(config);
        k = 0;
        state.ResumeTiming();
      }
      leader.step = k;
      const core::Sample& out = uav->step(k, leader_ptr);
      benchmark::DoNotOptimize(out);
      ++k;
    }
    benchmark::ClobberMemory();
    if (!uav->state().allFinite()) state.SkipWithError("state is no longer finite");
    state.SetItemsProcessed(state.iterations());
    state.counters["n"] = static_cast<double>(uav->state_size());
    state.counters["p"] = static_cast<double>(uav->input_size());
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}

/// One MRAC (or fixed-law) follower step of the Silver Fox longitudinal channel, n = 4, p = 2.
void BM_FollowerStepLongitudinal(benchmark::State& state, core::ControllerKind kind) {
  step_uav(state, kind, 1);
}

/// One open-loop lead step of the longitudinal channel.
void BM_LeadStepLongitudinal(benchmark::State& state) {
  step_uav(state, core::ControllerKind::kLead, 1);
}

/// One step of the wing UAV with both channels (n = 4 + 3, p = 2 + 2).
void BM_FollowerStepBothChannels(benchmark::State& state, core::ControllerKind kind) {
  step_uav(state, kind, 2);
}

/// One step of the lead UAV with both channels.
void BM_LeadStepBothChannels(benchmark::State& state) {
  step_uav(state, core::ControllerKind::kLead, 2);
}

/// The whole paper.yaml run (lead and wing, both channels, duration / dt + 1 steps) in this
/// process, no files written. Counters: simulated seconds per wall second, and formation steps
/// (every UAV stepped once) per second.
void BM_PaperRunInProcess(benchmark::State& state, core::ControllerKind kind) {
  try {
    const scenario::Scenario& s = paper();
    const auto& p = plans(kind);
    bool converged = true;
    for (auto _ : state) {
      sim::SimResult r = sim::run_inprocess(s, p, "");
      converged = converged && r.converged;
      benchmark::DoNotOptimize(r);
    }
    state.SetItemsProcessed(state.iterations() * (s.steps + 1));
    state.counters["sim_s_per_wall_s"] = benchmark::Counter(
        s.duration * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
    state.counters["converged"] = converged ? 1.0 : 0.0;
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}

using core::ControllerKind;

BENCHMARK_CAPTURE(BM_FollowerStepLongitudinal, mrac, ControllerKind::kMrac);
BENCHMARK_CAPTURE(BM_FollowerStepLongitudinal, fixed, ControllerKind::kFixed);
BENCHMARK(BM_LeadStepLongitudinal);
BENCHMARK_CAPTURE(BM_FollowerStepBothChannels, mrac, ControllerKind::kMrac);
BENCHMARK_CAPTURE(BM_FollowerStepBothChannels, fixed, ControllerKind::kFixed);
BENCHMARK(BM_LeadStepBothChannels);
BENCHMARK_CAPTURE(BM_PaperRunInProcess, mrac, ControllerKind::kMrac)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_PaperRunInProcess, fixed, ControllerKind::kFixed)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
