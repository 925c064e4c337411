// Closed-loop tests on the scenarios: the paper's claim (adaptive converges, fixed does not, with
// the analytic steady error), Theorem 1 in numbers, convergence in dt, projection, determinism,
// every multi-UAV scenario on every edge, and the bad-scenario corpus.
#include <gtest/gtest.h>

#include "test_support.h"

using wingman::testing::remove_if_passed;
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <fstream>
#include <sstream>

#include "wingman/core/linalg.h"
#include "wingman/core/predict.h"
#include "wingman/scenario/scenario.h"
#include "wingman/reference/links.h"
#include "wingman/reference/reference.h"
#include "wingman/sim/sim.h"

namespace fs = std::filesystem;
using namespace wingman;
using core::MatrixXd;
using core::VectorXd;

namespace {

const fs::path kSource = WINGMAN_SOURCE_DIR;

scenario::Scenario paper() { return scenario::load_scenario((kSource / "scenarios/paper.yaml").string()); }

using wingman::testing::read;
using wingman::testing::scenario_text;

/// Runs lead + one follower step by step, calling `each(k, lead sample, wing before its step)`.
template <class F>
void run_pair(const scenario::Scenario& s, const std::vector<scenario::UavPlan>& plans, F each) {
  const auto lead = s.formation.lead();
  const auto wing = s.formation.uav(lead).children.at(0);
  core::UavSim l(plans[lead].config), w(plans[wing].config);
  for (std::int64_t k = 0; k <= s.steps; ++k) {
    const core::Sample& ls = l.step(k, nullptr);
    each(k, ls, w);
    w.step(k, &ls);
  }
}

}  // namespace

TEST(Paper, AdaptiveConvergesFixedDoesNot) {
  const auto s = paper();
  const auto mrac = sim::run_inprocess(s, scenario::plan_formation(s, core::ControllerKind::kMrac), "");
  const auto fixed = sim::run_inprocess(s, scenario::plan_formation(s, core::ControllerKind::kFixed), "");
  const auto wing = *s.formation.find("wing");
  EXPECT_TRUE(mrac.converged);
  for (Eigen::Index j = 0; j < s.tolerance.size(); ++j)
    EXPECT_LE(std::fabs(mrac.tracking[wing].final_error[j]), s.tolerance[j]) << s.state_names[static_cast<std::size_t>(j)];
  EXPECT_FALSE(fixed.converged);
  EXPECT_GT(std::fabs(fixed.tracking[wing].final_error[0]), 100 * s.tolerance[0]);  // V
}

TEST(Paper, FixedLawSteadyErrorIsTheAnalyticOne) {
  // With Am = A, Bm = B (paper.yaml), k2 = I, k3 = 0 and k5 = 0, the error obeys
  // e' = Ae e + B (d - dm): at steady state e = -Ae^-1 B (d - dm), d and dm constant.
  const auto s = paper();
  const auto plans = scenario::plan_formation(s, core::ControllerKind::kFixed);
  const auto r = sim::run_inprocess(s, plans, "");
  const auto lead = s.formation.lead(), wing = *s.formation.find("wing");
  Eigen::Index o = 0;
  for (std::size_t c = 0; c < plans[wing].channels.size(); ++c) {
    const auto& d = plans[wing].channels[c].design;
    const auto& B = s.uavs[wing].B_true[c];
    const VectorXd dd = s.uavs[wing].disturbance[c](0.0) - s.uavs[lead].disturbance[c](0.0);
    const VectorXd e_ss = -d.Ae.lu().solve(B * dd);
    const VectorXd got = r.tracking[wing].final_error.segment(o, e_ss.size());
    EXPECT_LT((got - e_ss).norm(), 1e-6 * e_ss.norm()) << "channel " << c << ": " << got.transpose()
                                                          << " vs " << e_ss.transpose();
    o += e_ss.size();
  }
}

namespace {
/// Per channel of the wing: V at t = 0, the largest one-step rise of V, V at the end.
struct VTrace {
  std::vector<double> v0, worst_rise, last;
};

/// V = e'Pe + tr(Theta~' Ms^-1 Theta~) of eq. (24) (gains stacked: Theta~ = Theta - Theta*),
/// evaluated with the true k* of the simulated plant at every step of a paper.yaml run.
VTrace lyapunov_trace(double dt, double duration) {
  auto s = paper();
  s.dt = dt;
  s.steps = std::llround(duration / dt);
  const auto plans = scenario::plan_formation(s, core::ControllerKind::kMrac);
  const auto wing = *s.formation.find("wing");
  const auto& chans = plans[wing].channels;
  VTrace tr{std::vector<double>(chans.size(), -1), std::vector<double>(chans.size(), 0),
            std::vector<double>(chans.size(), 0)};
  run_pair(s, plans, [&](std::int64_t, const core::Sample& ls, const core::UavSim& w) {
    const VectorXd x = w.state();
    Eigen::Index o = 0;
    for (std::size_t c = 0; c < chans.size(); ++c) {
      const auto n = chans[c].design.P.rows();
      const VectorXd e = x.segment(o, n) - ls.x.segment(o, n);
      const MatrixXd tt = w.gains(c) - chans[c].theta_star;
      const double V = e.dot(chans[c].design.P * e) +
                       (tt.transpose() * chans[c].truth.Ms.llt().solve(tt)).trace();
      if (tr.v0[c] < 0)
        tr.v0[c] = V;
      else
        tr.worst_rise[c] = std::max(tr.worst_rise[c], V - tr.last[c]);
      tr.last[c] = V;
      o += n;
    }
  });
  return tr;
}
}  // namespace

TEST(Paper, LyapunovFunctionDoesNotIncrease) {
  // Theorem 1: V' = -e'Qe <= 0 (eq. 31). Along the discretized run V may rise only by the
  // integration error, which must shrink with dt; and V falls overall.
  const VTrace a = lyapunov_trace(1e-3, 20), b = lyapunov_trace(5e-4, 20);
  for (std::size_t c = 0; c < a.v0.size(); ++c) {
    EXPECT_GT(a.v0[c], 0);
    EXPECT_LT(a.worst_rise[c], 1e-4 * a.v0[c]) << "channel " << c;
    EXPECT_LT(b.worst_rise[c], 0.6 * a.worst_rise[c] + 1e-15 * a.v0[c]) << "channel " << c;
    EXPECT_LT(a.last[c], a.v0[c]) << "channel " << c;  // gains need not reach Theta* (Remark 3)
    std::cout << "channel " << c << ": V(0) " << a.v0[c] << ", V(20 s) " << a.last[c]
              << ", worst one-step rise " << a.worst_rise[c] << " (dt 1 ms), " << b.worst_rise[c]
              << " (dt 0.5 ms)\n";
  }
}

TEST(Paper, GainsStayBoundedAndInsideTheProjectionBound) {
  auto s = paper();
  auto plans = scenario::plan_formation(s, core::ControllerKind::kMrac);
  const auto wing = *s.formation.find("wing");
  double free_max = 0;
  run_pair(s, plans, [&](std::int64_t, const core::Sample&, const core::UavSim& w) {
    for (std::size_t c = 0; c < w.channels(); ++c) free_max = std::max(free_max, w.gains(c).norm());
  });
  double star = 0, init = 0;
  for (std::size_t c = 0; c < plans[wing].channels.size(); ++c) {
    star = std::max(star, plans[wing].channels[c].theta_star.norm());
    init = std::max(init, plans[wing].config.channels[c].theta0.norm());
  }
  EXPECT_LT(free_max, 10 * (star + init));  // bounded (Theorem 1)
  // With projection on a bound just above the ideal and initial gains, the bound holds and the
  // errors still converge.
  const double bound = 1.05 * std::max(star, init);
  ASSERT_LT(bound, free_max) << "the test needs a bound the free run exceeds";
  for (auto& c : plans[wing].config.channels) c.projection_bound = bound;
  double proj_max = 0;
  VectorXd last_error;
  run_pair(s, plans, [&](std::int64_t, const core::Sample& ls, const core::UavSim& w) {
    for (std::size_t c = 0; c < w.channels(); ++c) proj_max = std::max(proj_max, w.gains(c).norm());
    last_error = w.state() - ls.x;
  });
  EXPECT_LE(proj_max, bound * (1 + 1e-12));
  EXPECT_LT(last_error.cwiseAbs().maxCoeff(), 1e-3);
}

TEST(Paper, ConvergesToTheContinuousTimeSolutionAsDtShrinks) {
  // Wing state at t = 2 s for dt = 4, 2, 1, 0.5 ms against dt = 1/32 ms: first order (the held
  // leader sample), so each halving of dt about halves the error.
  auto at_two_seconds = [](double dt) {
    auto s = paper();
    s.dt = dt;
    s.steps = std::llround(2.0 / dt);
    const auto plans = scenario::plan_formation(s, core::ControllerKind::kMrac);
    VectorXd x;
    run_pair(s, plans, [&](std::int64_t k, const core::Sample&, const core::UavSim& w) {
      if (k == s.steps) x = w.state();
    });
    return x;
  };
  const VectorXd ref = at_two_seconds(1.0 / 32000);
  double prev = 0;
  for (double dt : {4e-3, 2e-3, 1e-3, 5e-4}) {
    const double err = (at_two_seconds(dt) - ref).norm();
    if (prev > 0) {  // about first order (ratio 2), never worse
      EXPECT_GT(prev / err, 1.8) << "dt " << dt;
      EXPECT_LT(prev / err, 4.5) << "dt " << dt;
    }
    prev = err;
  }
  EXPECT_LT(prev, 1e-2 * ref.norm());
}

TEST(Scenarios, EveryMultiUavScenarioConvergesOnEveryEdge) {
  for (const char* name : {"chain5", "v7", "tree15", "star10"}) {
    const auto s = scenario::load_scenario((kSource / "scenarios" / (std::string(name) + ".yaml")).string());
    ASSERT_GE(s.formation.size(), 5u);
    const auto r = sim::run_inprocess(s, scenario::plan_formation(s), "");
    for (topology::UavIndex i = 0; i < s.formation.size(); ++i) {
      if (!s.formation.uav(i).leader) continue;
      EXPECT_TRUE(r.tracking[i].converged) << name << ": " << s.formation.uav(i).id << " error "
                                           << r.tracking[i].final_error.transpose();
      // ... and each edge had something to reject: its plant or disturbance differs from its
      // leader's.
      const auto& u = s.uavs[i];
      const auto& l = s.uavs[*s.formation.uav(i).leader];
      bool differs = false;
      for (std::size_t c = 0; c < u.A_true.size(); ++c)
        differs = differs || u.B_true[c] != l.B_true[c] || u.A_true[c] != l.A_true[c] ||
                  (u.disturbance[c](3.0) - l.disturbance[c](3.0)).norm() > 0;
      EXPECT_TRUE(differs) << name << ": " << u.id;
    }
    EXPECT_TRUE(r.converged) << name;
    const auto fixed = sim::run_inprocess(s, scenario::plan_formation(s, core::ControllerKind::kFixed), "");
    EXPECT_FALSE(fixed.converged) << name;
  }
}

TEST(Records, TrajectoryAndSummaryAreDeterministic) {
  const auto s = paper();
  const auto plans = scenario::plan_formation(s);
  const std::string pid = std::to_string(::getpid());
  const fs::path a = fs::temp_directory_path() / ("wingman_sim_test_a_" + pid);
  const fs::path b = fs::temp_directory_path() / ("wingman_sim_test_b_" + pid);
  sim::run_inprocess(s, plans, a.string());
  sim::run_inprocess(s, plans, b.string());
  const std::string ta = read(a / "trajectory.csv");
  EXPECT_EQ(ta, read(b / "trajectory.csv"));
  EXPECT_EQ(ta.substr(0, ta.find('\n')), "t,uav,V,alpha,q,theta,beta,p,r,delta_e,delta_T,delta_a,delta_r");
  // one row per UAV per recorded step, the last included: 60000 / 10 + 1 steps, 2 UAVs.
  EXPECT_EQ(std::count(ta.begin(), ta.end(), '\n'), 1 + 2 * 6001);
  EXPECT_NE(ta.find("\n60,wing,"), std::string::npos);
  const std::string js = read(a / "summary.json");
  for (const char* key : {"\"scenario\": \"paper\"", "\"controller\": \"mrac\"", "\"mode\": \"inprocess\"",
                          "\"steps\": 60000", "\"converged\": true", "\"converge_time\"", "\"final_error_norm\""})
    EXPECT_NE(js.find(key), std::string::npos) << key;
  EXPECT_FALSE(fs::exists(a / "trajectory.csv.partial"));
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(ScenarioCorpus, EveryBadScenarioGivesItsMessage) {
  const fs::path dir = kSource / "tests/scenario/bad";
  std::size_t n = 0;
  const auto cwd = fs::current_path();
  fs::current_path(dir);  // messages name files as given: relative here
  for (const auto& e : fs::directory_iterator(".")) {
    if (e.path().extension() != ".yaml") continue;
    ++n;
    const std::string want = read(fs::path(e.path()).replace_extension(".expected"));
    std::string got;
    try {
      const auto s = scenario::load_scenario(e.path().filename().string());
      scenario::plan_formation(s);
      got = "(accepted)";
    } catch (const topology::TopologyError& err) {
      got = err.what();
    } catch (const std::exception& err) {
      got = err.what();
    }
    EXPECT_EQ(got + "\n", want) << e.path();
  }
  fs::current_path(cwd);
  EXPECT_GE(n, 25u);
}

TEST(ScenarioWildcard, StarEntryStandsForEveryUavNotListed) {
  const fs::path dir = fs::temp_directory_path() / ("wingman_wildcard_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    std::ofstream dot(dir / "t.dot");
    dot << "digraph t { lead -> { a b }; a -> c; }\n";
    std::ofstream y(dir / "t.yaml");
    y << "topology: t.dot\ntime: {dt: 1 ms, duration: 1 s}\nuavs:\n  lead: {}\n"
         "  a: {initial_state: {longitudinal: [1 m/s, 0, 0, 0]}}\n"
         "  \"*\": {initial_state: {longitudinal: [2 m/s, 0, 0, 0]}}\n";
  }
  const auto s = scenario::load_scenario((dir / "t.yaml").string());
  EXPECT_EQ(s.uavs[*s.formation.find("a")].x0[0][0], 1.0);
  EXPECT_EQ(s.uavs[*s.formation.find("b")].x0[0][0], 2.0);
  EXPECT_EQ(s.uavs[*s.formation.find("c")].x0[0][0], 2.0);
  EXPECT_EQ(s.uavs[*s.formation.find("lead")].x0[0][0], 0.0);  // listed: its own entry
  remove_if_passed(dir);
}

// An agent plans only its own UAV (scenario::plan_uav); it must fly exactly what the in-process
// simulator flies from plan_formation, bit for bit.
TEST(Plan, EachUavsOwnPlanFliesLikeTheFormationsPlan) {
  const auto s = scenario::load_scenario((kSource / "scenarios/tree15.yaml").string());
  const auto all = scenario::plan_formation(s);
  std::vector<std::unique_ptr<core::UavSim>> a(s.formation.size()), b(s.formation.size());
  for (topology::UavIndex i = 0; i < s.formation.size(); ++i) {
    a[i] = std::make_unique<core::UavSim>(all[i].config);
    b[i] = std::make_unique<core::UavSim>(scenario::plan_uav(s, i).config);
  }
  std::vector<core::Sample> sa(s.formation.size()), sb(s.formation.size());
  for (std::int64_t k = 0; k <= 500; ++k)
    for (topology::UavIndex i : s.formation.topological_order()) {
      const auto leader = s.formation.uav(i).leader;
      sa[i] = a[i]->step(k, leader ? &sa[*leader] : nullptr);
      sb[i] = b[i]->step(k, leader ? &sb[*leader] : nullptr);
      ASSERT_TRUE(sa[i].x == sb[i].x && sa[i].u == sb[i].u) << s.formation.uav(i).id << " step " << k;
    }
  EXPECT_THROW(scenario::plan_uav(s, s.formation.size()), std::out_of_range);
}

// Designs are kept per process (scenario::plan_uav_against): a plan for other weights or another
// nominal model is designed anew, never taken from what an earlier plan computed, and a design
// reused is the one a fresh computation gives (core::design_channel, called here directly).
TEST(Plan, AKeptDesignIsReusedOnlyForTheSameModelsAndWeights) {
  auto s = scenario::load_scenario((kSource / "scenarios/paper.yaml").string());
  const topology::UavIndex wing = *s.formation.find("wing");
  const auto& frame = s.airframes.at(s.uavs[wing].airframe);
  const auto& lead_frame = s.airframes.at(s.uavs[*s.formation.uav(wing).leader].airframe);
  const auto fresh = [&](const scenario::Scenario& sc, std::size_t c) {
    const scenario::ChannelDesignSpec& d = sc.uavs[wing].design[c];
    return core::design_channel(frame[c], lead_frame[c], core::DesignWeights{d.lq_Q, d.lq_R, d.lyap_Q, d.S, d.Be});
  };
  const auto first = scenario::plan_uav(s, wing);
  const auto again = scenario::plan_uav(s, wing);
  for (std::size_t c = 0; c < frame.size(); ++c) {
    EXPECT_TRUE(first.channels[c].design.G == again.channels[c].design.G);
    EXPECT_TRUE(first.channels[c].design.G == fresh(s, c).G) << "channel " << c;
    EXPECT_TRUE(first.channels[c].design.P == fresh(s, c).P) << "channel " << c;
  }
  // Other weights (S doubled, then a different LQ weight): other designs, each as computed.
  s.uavs[wing].design[0].S *= 2.0;
  const auto other_s = scenario::plan_uav(s, wing);
  EXPECT_FALSE(other_s.channels[0].design.G == first.channels[0].design.G);
  EXPECT_TRUE(other_s.channels[0].design.G == fresh(s, 0).G);
  EXPECT_TRUE(other_s.channels[1].design.G == first.channels[1].design.G);  // channel 1 unchanged
  s.uavs[wing].design[0].lq_Q(0, 0) *= 3.0;
  const auto other_q = scenario::plan_uav(s, wing);
  EXPECT_FALSE(other_q.channels[0].design.P == other_s.channels[0].design.P);
  EXPECT_TRUE(other_q.channels[0].design.P == fresh(s, 0).P);
}

namespace {
/// The paper pair with `extra` appended (a network: or events: section).
scenario::Scenario paper_with(const std::string& extra, const std::string& name) {
  return scenario::parse_scenario(scenario_text(kSource, "paper") + "\n" + extra + "\n", name + ".yaml");
}
}  // namespace

// The reference rule (reference/reference.h), checked by hand on the paper pair: at step k the wing flies on the
// newest sample of the lead of a step j <= k - delay that the seeded loss did not drop, adapting
// while k - j <= stale_after and with adaptation frozen beyond; before the first, holding its input.
// predict: hold flies on that sample as it is; predict: model on it propagated to step k with the
// lead's nominal model, its applied input and the residual of the last two samples flown
// (core::LeaderPredictor), bit for bit.
TEST(Faults, DelayedAndLostSamplesFollowTheHoldRule) {
  struct Case {
    const char* network;
    std::int64_t delay;
    double loss;
    std::uint64_t seed;
  };
  const auto clean = sim::run_inprocess(paper(), scenario::plan_formation(paper()), "");
  for (const Case& c : {Case{"network: {delay: 7 ms", 7, 0, 1},
                        Case{"network: {loss: 0.3, seed: 11", 0, 0.3, 11},
                        // The hold rule alone: the re-synchronisation after a gap has its own tests (Resync.*).
                        Case{"network: {delay: 3 steps, loss: 0.8, seed: 5, stale_after: 4 ms, resync: off", 3, 0.8, 5}})
  for (const bool predict : {false, true}) {
    const std::string network = std::string(c.network) + (predict ? ", predict: model}" : ", predict: hold}");
    SCOPED_TRACE(network);
    const auto s = paper_with(network, "rule");
    const auto plans = scenario::plan_formation(s);
    const auto r = sim::run_inprocess(s, plans, "");
    const auto li = *s.formation.find("lead"), wi = *s.formation.find("wing");
    core::UavSim lead(plans[li].config), wing(plans[wi].config);
    // predict: model: the sample flown, propagated to step k with the lead's nominal model.
    const core::LeaderPredictor predictor(s.airframes.at(s.uavs[li].airframe), s.dt,
                                          s.faults.leader_timeout + c.delay);
    std::vector<core::Sample> lead_samples;
    std::int64_t newest = -1, dropped = 0, no_reference = 0;
    core::Sample last, predicted;
    core::UavStateVector residual;
    std::int64_t last_flown = -1;
    bool has_residual = false;
    for (std::int64_t k = 0; k <= s.steps; ++k) {
      lead_samples.push_back(lead.step(k, nullptr));
      const std::int64_t j = k - c.delay;
      if (j >= 0) {
        if (reference::dropped(c.seed, "lead", "wing", j, c.loss))
          ++dropped;
        else
          newest = j;
      }
      const bool fresh = newest >= 0 && k - newest <= s.faults.stale_after;
      no_reference += !fresh;
      const core::Sample* flown = newest >= 0 ? &lead_samples[static_cast<std::size_t>(newest)] : nullptr;
      if (predict && flown) {  // the residual of the last two samples flown, then step k
        if (last_flown >= 0 && newest > last_flown) {
          predictor.residual(lead_samples[static_cast<std::size_t>(last_flown)], *flown, residual);
          has_residual = true;
        }
        last_flown = newest;
        if (flown->step < k) {
          predictor.predict(*flown, has_residual ? &residual : nullptr, k, predicted);
          flown = &predicted;
        }
      }
      last = wing.step(k, flown, fresh);
    }
    EXPECT_EQ(r.final_samples[wi].x, last.x);
    EXPECT_EQ(r.final_samples[wi].u, last.u);
    EXPECT_EQ(r.info.no_reference_steps.at(wi), no_reference);
    if (c.loss > 0) {
      EXPECT_NEAR(static_cast<double>(dropped) / static_cast<double>(s.steps), c.loss, 0.01);
    }
    EXPECT_NE(r.final_samples[wi].x, clean.final_samples[wi].x);  // the network changed something
  }
}

// The realtime jitter buffer of the reference rule (reference/reference.h): the lead's samples arrive in bursts of one publish
// period (10 steps), in order, each late by up to 60 steps at random, one lost, then on time.
// With a playout the wing's reference is the lead's trajectory delayed by P: it never goes back,
// advances at most 2 steps per step (1, or 2 while catching up), halts only when a burst is later
// than it has ever been, is always a sample that arrived, and comes back to P0 once the bursts are
// on time. Without one (the newest usable sample) it is a staircase. Freshness and liveness are
// judged on the newest arrival.
TEST(Faults, RealtimePlayoutTurnsLateBurstsIntoASmoothDelayedReference) {
  const auto s = paper();
  const auto lead = *s.formation.find("lead"), wing = *s.formation.find("wing");
  constexpr std::int64_t kChunk = 10, kP0 = 20, kLost = 50, kCalm = 150, kSilent = 250;
  std::uint64_t rng = 12345;
  std::vector<std::int64_t> late;  // per burst, in steps
  for (std::int64_t c = 0; c < kSilent; ++c) {
    rng = rng * 6364136223846793005ull + 1442695040888963407ull;
    late.push_back(c < kCalm ? static_cast<std::int64_t>((rng >> 33) % 61) : 3);
  }
  std::vector<std::int64_t> at;  // the step burst c reaches the wing: in order, as DDS delivers
  for (std::int64_t c = 0; c < kSilent; ++c)
    at.push_back(std::max(c ? at.back() : 0, c * kChunk + kChunk - 1 + late[static_cast<std::size_t>(c)]));
  struct Seen {
    std::int64_t max_step = 0, halts = 0, catchups = 0, deepest = 0, p_end = 0, fresh_after_silence = 0;
    std::int64_t calm_steps_not_one = 0;
    bool went_back = false, not_arrived = false;
  };
  auto fly = [&](std::int64_t playout) {
    reference::LinkModel::Mode mode;
    mode.observed = wing;
    mode.playout = playout;
    reference::LinkModel m(s, mode);
    std::vector<bool> arrived;
    std::int64_t prev = -1, newest = -1;
    Seen seen;
    const std::int64_t end = kSilent * kChunk + 2 * s.faults.stale_after;
    for (std::int64_t k = 0; k < end; ++k) {
      for (std::int64_t c = 0; c < kSilent; ++c)  // bursts that reach the wing by step k
        if (c != kLost && at[static_cast<std::size_t>(c)] == k)
          for (std::int64_t j = c * kChunk; j < (c + 1) * kChunk; ++j) {
            m.arrived(wing, lead, j);
            if (static_cast<std::size_t>(j) >= arrived.size()) arrived.resize(static_cast<std::size_t>(j) + 1);
            arrived[static_cast<std::size_t>(j)] = true;
            newest = std::max(newest, j);
          }
      m.advance(k);
      EXPECT_EQ(*m.leader(wing), lead);
      EXPECT_EQ(m.fresh(wing), newest >= 0 && k - newest <= s.faults.stale_after) << "k = " << k;
      const auto j = m.sample_step(wing);
      if (!j) {
        EXPECT_EQ(prev, -1) << "k = " << k;
        continue;
      }
      if (!arrived.at(static_cast<std::size_t>(*j))) seen.not_arrived = true;
      if (prev >= 0) {
        const std::int64_t d = *j - prev;
        if (d < 0) seen.went_back = true;
        const bool across_lost = prev < (kLost + 1) * kChunk && *j >= kLost * kChunk;
        if (!across_lost) seen.max_step = std::max(seen.max_step, d);
        if (k < kSilent * kChunk) {
          seen.halts += d == 0;
          seen.catchups += std::max<std::int64_t>(0, d - 1);  // P shrank by d - 1
        }
        if (k > (kCalm + 60) * kChunk && k < kSilent * kChunk && d != 1) ++seen.calm_steps_not_one;
      }
      if (k < kSilent * kChunk) seen.deepest = std::max(seen.deepest, k - newest);
      if (k == kSilent * kChunk - 1) seen.p_end = m.playout_delay(wing);
      if (k >= kSilent * kChunk + s.faults.stale_after + kChunk + 3 && m.fresh(wing)) ++seen.fresh_after_silence;
      prev = *j;
    }
    return seen;
  };
  const Seen smooth = fly(kP0);
  EXPECT_FALSE(smooth.went_back);
  EXPECT_FALSE(smooth.not_arrived);
  EXPECT_LE(smooth.max_step, 2);
  EXPECT_GE(smooth.max_step, 1);
  // Each halt raises P by one and each catch-up lowers it by one, and P never exceeds the
  // deepest lateness seen: the reference halts only where a burst is later than ever before.
  EXPECT_LE(smooth.halts, smooth.deepest + smooth.catchups);
  EXPECT_EQ(smooth.calm_steps_not_one, 0);
  EXPECT_EQ(smooth.p_end, kP0);
  EXPECT_EQ(smooth.fresh_after_silence, 0);
  const Seen staircase = fly(0);
  EXPECT_FALSE(staircase.went_back);
  EXPECT_GE(staircase.max_step, kChunk);  // the newest usable sample jumps by whole bursts
  EXPECT_GT(staircase.halts, 5 * smooth.halts);
}

// The jitter buffer after a long silence (a cut link restored): it does not wait through the
// hole the silence left (those samples never come), it resumes on the first sample after it
// within the playout P0, like the hold rule's jump. One lost message (a hole shorter than P0) is
// held through, as the hold rule says, even while P is long after a late chunk.
TEST(Faults, RealtimePlayoutResumesAfterAHoleWithinItsPlayout) {
  const auto s = paper();
  const auto lead = *s.formation.find("lead"), wing = *s.formation.find("wing");
  constexpr std::int64_t kChunk = 10, kP0 = 20, kCutFrom = 1000, kCutTo = 1500, kEnd = 3000;
  constexpr std::int64_t kLate = 20, kLateBy = 60, kLost = 30;  // chunk numbers; steps
  reference::LinkModel::Mode mode;
  mode.observed = wing;
  mode.playout = kP0;
  reference::LinkModel m(s, mode);
  std::int64_t resumed = -1, p_before_loss = 0, held_before_hole = 0;
  for (std::int64_t k = 0; k < kEnd; ++k) {
    // Each chunk on time, except chunk kLate (kLateBy steps late, with those that queue behind
    // it: in order), chunk kLost (lost) and those of the cut.
    const std::int64_t c = k / kChunk;
    if (k % kChunk == kChunk - 1 && (k < kCutFrom || k >= kCutTo) && c != kLost && (c < kLate || c > kLate + kLateBy / kChunk))
      for (std::int64_t j = k - kChunk + 1; j <= k; ++j) m.arrived(wing, lead, j);
    if (k == (kLate + 1) * kChunk - 1 + kLateBy)  // the late chunk and the ones behind it
      for (std::int64_t j = kLate * kChunk; j <= k; ++j) m.arrived(wing, lead, j);
    m.advance(k);
    if (k == kLost * kChunk - 1) p_before_loss = m.playout_delay(wing);
    const auto j = m.sample_step(wing);
    if (k < kChunk + kP0) continue;  // the first sample is flown once it is P0 old
    ASSERT_TRUE(j.has_value()) << "k = " << k;
    if (k < kLate * kChunk) {
      EXPECT_LE(k - *j, kP0 + kChunk) << "k = " << k;
    }
    if (resumed < 0 && *j >= kCutTo) resumed = k;
    held_before_hole += *j == kLost * kChunk - 1;  // the sample before the lost chunk
  }
  ASSERT_GT(p_before_loss, kP0 + kLateBy / 2);  // the late chunk raised P
  EXPECT_GE(held_before_hole, kChunk);  // held through the lost chunk's 10 steps, not jumped
  ASSERT_GE(resumed, kCutTo + kChunk - 1);
  // The first sample after the hole arrives at kCutTo + kChunk - 1 and is flown within P0 of it
  // (waiting through the hole as well would take the 500 steps of the cut).
  EXPECT_LE(resumed - (kCutTo + kChunk - 1), kP0);
  EXPECT_LE(m.playout_delay(wing), kP0 + kChunk);  // and P is back near P0 by the end
}

// A scheduled loss: the lost UAV's rows end, its follower switches to its first live backup
// (priority: nominal, then backups in file order) and re-converges; the events are recorded.
TEST(Faults, LostLeaderFailsOverToTheFirstBackup) {
  const auto s = scenario::load_scenario((kSource / "scenarios/backup9_lost.yaml").string());
  const fs::path out = fs::temp_directory_path() / ("wingman-failover-" + std::to_string(::getpid()));
  const auto r = sim::run_inprocess(s, scenario::plan_formation(s), out.string());
  const auto slot = *s.formation.find("slot"), tail = *s.formation.find("tail");
  EXPECT_EQ(r.info.final_leader.at(slot), "left1");
  EXPECT_EQ(r.info.lost_at.at(tail), 20000);
  ASSERT_EQ(r.info.events.size(), 2u);
  EXPECT_EQ(sim::to_string(r.info.events[0]), "t = 20 s: tail lost (scheduled)");
  EXPECT_EQ(sim::to_string(r.info.events[1]), "t = 20 s: slot switched from tail to left1 (lost)");
  EXPECT_TRUE(r.tracking[slot].converged);
  EXPECT_GT(*r.tracking[slot].converge_time, 20.0);  // it converged again, after the switch
  const std::string tr = read(out / "trajectory.csv");
  // 9001 recorded steps over 90 s for the 8 others, 2000 (before 20 s) for tail.
  EXPECT_EQ(std::count(tr.begin(), tr.end(), '\n') - 1, 8 * 9001 + 2000);
  EXPECT_EQ(tr.find("\n20,tail,"), std::string::npos);
  const std::string js = read(out / "summary.json");
  EXPECT_NE(js.find("\"final_leader\": \"left1\""), std::string::npos);
  EXPECT_NE(js.find("\"kind\": \"switch\""), std::string::npos);
  fs::remove_all(out);
}

// Policies without a live backup: grandparent (default), hold, end.
TEST(Faults, NoLiveBackupAppliesTheScenariosPolicy) {
  const std::string lost = "events:\n  - {at: 5 s, lost: a}\n";
  auto tree = [&](const std::string& policy) {
    return scenario::parse_scenario(scenario_text(kSource, "tree15", {{"duration: 120 s", "duration: 10 s"}}) +
                                        "\n" + lost + "network: {no_leader: " + policy + "}\n",
                                    "policy.yaml");
  };
  {
    const auto s = tree("grandparent");
    const auto r = sim::run_inprocess(s, scenario::plan_formation(s), "");
    EXPECT_EQ(r.info.final_leader.at(*s.formation.find("a1")), "lead");
    EXPECT_EQ(r.info.final_leader.at(*s.formation.find("a11")), "a1");
  }
  {
    const auto s = tree("hold");
    const auto r = sim::run_inprocess(s, scenario::plan_formation(s), "");
    const auto a1 = *s.formation.find("a1");
    EXPECT_EQ(r.info.final_leader.at(a1), "a");
    EXPECT_EQ(r.info.no_reference_steps.at(a1), 10000 - 5000 + 1 - s.faults.stale_after);
  }
  {
    const auto s = tree("end");
    const auto r = sim::run_inprocess(s, scenario::plan_formation(s), "");
    for (const char* id : {"a", "a1", "a2"}) EXPECT_GE(r.info.lost_at.at(*s.formation.find(id)), 5000) << id;
    // a's followers end; theirs in turn fall back on... nothing above a1 is live: they end too.
    EXPECT_GE(r.info.lost_at.at(*s.formation.find("a11")), 5000);
    EXPECT_EQ(r.info.lost_at.at(*s.formation.find("b1")), -1);
  }
}

namespace {
/// scenarios/NAME.yaml with each of `edits` (text, with) applied once.
scenario::Scenario edited(const std::string& name,
                          const std::vector<std::pair<std::string, std::string>>& edits) {
  return scenario::parse_scenario(scenario_text(kSource, name, edits), name + "_edited.yaml");
}
}  // namespace

// The reference rule by hand on the 50 ms chain when uav2 is lost at 5 s and its follower holds
// on (no_leader: hold): uav3 flies on uav2's sample of step min(k - 50, L - 1), the ones sent
// before the loss still arriving over the delay, adapting while that sample is at most
// stale_after old; uav4 follows uav3 as before.
TEST(Faults, AFollowerHoldingOnALostLeaderFliesOnEverySampleSentBeforeTheLoss) {
  const auto s = edited("chain5_delay", {{"duration: 90 s", "duration: 7 s"},
                                         {"  delay: 50 ms\n", "  delay: 50 ms\n  no_leader: hold\n"
                                                              "events:\n  - {at: 5 s, lost: uav2}\n"}});
  const auto plans = scenario::plan_formation(s);
  const auto r = sim::run_inprocess(s, plans, "");
  const std::int64_t d = 50, L = 5000;
  std::vector<topology::UavIndex> chain{s.formation.lead()};
  for (const char* id : {"uav1", "uav2", "uav3", "uav4"}) chain.push_back(*s.formation.find(id));
  std::vector<core::UavSim> uav;
  for (auto i : chain) uav.emplace_back(plans[i].config);
  std::vector<std::vector<core::Sample>> flown(chain.size());
  std::int64_t no_reference = 0;
  for (std::int64_t k = 0; k <= s.steps; ++k) {
    flown[0].push_back(uav[0].step(k, nullptr));
    for (std::size_t c = 1; c < chain.size(); ++c) {
      if (c == 2 && k >= L) continue;  // uav2 has left
      std::int64_t j = k - d;
      if (c == 3) j = std::min(j, L - 1);
      const bool fresh = j >= 0 && k - j <= s.faults.stale_after;
      if (c == 3) no_reference += !fresh;
      flown[c].push_back(uav[c].step(k, j >= 0 ? &flown[c - 1][static_cast<std::size_t>(j)] : nullptr, fresh));
    }
  }
  EXPECT_EQ(r.info.lost_at.at(chain[2]), L);
  EXPECT_EQ(r.info.final_leader.at(chain[3]), "uav2");
  EXPECT_EQ(r.info.no_reference_steps.at(chain[3]), no_reference);
  for (const std::size_t c : {std::size_t{3}, std::size_t{4}}) {
    SCOPED_TRACE(s.formation.uav(chain[c]).id);
    EXPECT_TRUE(r.final_samples[chain[c]].x == flown[c].back().x);
    EXPECT_TRUE(r.final_samples[chain[c]].u == flown[c].back().u);
  }
}

// Re-parenting keeps the follower's controller kind: the rule plans the controller against the
// new leader with the kind of the plan the follower was built with (`wingman sim --controller
// fixed` over the scenario's adaptive law included), once, and core takes that plan; a plan of
// another kind core refuses outright (a mismatch could not fly on silently). The override and
// a scenario that names the fixed law fly the same run through the switches.
TEST(Faults, ReparentingKeepsTheFollowersControllerKind) {
  const auto s = edited("v7_switch", {});
  const auto left3 = *s.formation.find("left3"), right2 = *s.formation.find("right2");
  for (const auto kind : {core::ControllerKind::kFixed, core::ControllerKind::kMrac}) {
    SCOPED_TRACE(scenario::to_string(kind));
    const auto plans = scenario::plan_formation(s, kind);
    reference::LinkModel m(s);
    reference::FollowerReference f(m, left3, plans[left3].config);
    core::UavSim uav(plans[left3].config);
    std::optional<core::UavConfig> plan;
    std::int64_t at = -1;
    for (std::int64_t k = 0; k <= s.steps && !plan; ++k) {
      m.advance(k);
      if ((plan = f.reparent())) at = k;
    }
    ASSERT_TRUE(plan.has_value());
    EXPECT_EQ(at, 30000);  // the scheduled switch at 30 s
    EXPECT_EQ(f.planned_for(), right2);
    for (const auto& ch : plan->channels) EXPECT_EQ(ch.kind, kind);
    EXPECT_NO_THROW(uav.reparent(*plan));
    EXPECT_FALSE(f.reparent().has_value());  // once
  }
  core::UavSim fixed(scenario::plan_formation(s, core::ControllerKind::kFixed)[left3].config);
  EXPECT_THROW(fixed.reparent(scenario::plan_uav_against(s, left3, right2).config), std::invalid_argument);
  const auto s_fixed = edited("v7_switch", {{"controller: mrac", "controller: fixed"}});
  const auto a = sim::run_inprocess(s, scenario::plan_formation(s, core::ControllerKind::kFixed), "");
  const auto b = sim::run_inprocess(s_fixed, scenario::plan_formation(s_fixed), "");
  EXPECT_EQ(a.info.controller, "fixed");
  EXPECT_EQ(a.info.events.size(), 4u);
  EXPECT_EQ(a.info.events.size(), b.info.events.size());
  for (topology::UavIndex i = 0; i < s.formation.size(); ++i) {
    EXPECT_TRUE(a.final_samples[i].x == b.final_samples[i].x) << s.formation.uav(i).id;
    EXPECT_TRUE(a.final_samples[i].u == b.final_samples[i].u) << s.formation.uav(i).id;
  }
}

namespace {
/// tree15 flown through the transient with the link a -> a1 cut at 0.2 s and restored at 6 s,
/// a1 holding on its last sample meanwhile (no failover: stale_after 10 ms, leader_timeout
/// 20 s), with `resync` as the network's `resync:` (empty: the default).
scenario::Scenario tree15_gap(const std::string& resync) {
  return edited("tree15", {{"\ndefaults:",
                            "\nnetwork: {stale_after: 10 ms, leader_timeout: 20 s" +
                                (resync.empty() ? std::string() : ", resync: " + resync) +
                                "}\nevents:\n  - {at: 0.2 s, cut: a -> a1}\n"
                                "  - {at: 6 s, restore: a -> a1}\n\ndefaults:"}});
}
}  // namespace

// Re-synchronisation after a gap (reference.h): at the restore the reference a1 flies on
// starts from a1's own state instead of jumping to its leader's live sample, and moves to it
// with the time constant (5 s by default): a1 stays close to that reference (no jump of the
// tracking error), the whole tree converges, and the offset is gone before the end.
TEST(Resync, ARestoredLinkInTheTransientIsReSynchronisedAndTheTreeConverges) {
  const auto s = tree15_gap("");
  EXPECT_EQ(s.faults.resync_steps, 5000);
  const auto plans = scenario::plan_formation(s);
  const auto r = sim::run_inprocess(s, plans, "");
  EXPECT_TRUE(r.converged);
  for (const auto& x : r.final_samples) EXPECT_TRUE(x.x.allFinite() && x.u.allFinite());
  // Step by step through the restore: the reference of a1 right after it is a1 itself.
  const auto a1 = *s.formation.find("a1"), a = *s.formation.find("a");
  reference::LinkModel m(s);
  reference::FollowerReference f(m, a1, plans[a1].config);
  EXPECT_FALSE(f.resyncing());
  std::vector<core::UavSim> uavs;
  for (const auto& p : plans) uavs.emplace_back(p.config);
  // A source holding every sample of the chain lead -> a -> a1 so far (all a1 flies on).
  struct History final : reference::SampleSource {
    std::vector<std::vector<core::Sample>> of;
    const core::Sample* at(topology::UavIndex c, std::int64_t j) const override {
      return j >= 0 && j < static_cast<std::int64_t>(of[c].size()) ? &of[c][static_cast<std::size_t>(j)] : nullptr;
    }
    const core::Sample* newest(topology::UavIndex c) const override { return of[c].empty() ? nullptr : &of[c].back(); }
    const core::Sample* last_recorded(topology::UavIndex c) const override { return newest(c); }
  } src;
  src.of.resize(s.formation.size());
  const topology::UavIndex lead = s.formation.lead();
  reference::FollowerReference fa(m, a, plans[a].config);
  for (std::int64_t k = 0; k <= 6000; ++k) {
    m.advance(k);
    src.of[lead].push_back(uavs[lead].step(k, nullptr));
    const auto ia = fa.input(k, src, uavs[a]);
    src.of[a].push_back(uavs[a].step(k, ia.law, ia.adapt));
    const core::VectorXd x_a1 = uavs[a1].state();
    const auto in = f.input(k, src, uavs[a1]);
    if (k == 6000) {
      EXPECT_TRUE(f.resyncing());
      EXPECT_LT((in.law->x - x_a1).norm(), 1e-12);        // it starts from where a1 is
      EXPECT_EQ(in.track, &src.of[a].back());              // tracked against its leader
      EXPECT_GT((in.law->x - src.of[a].back().x).norm(), 0.1);  // which is elsewhere
    } else {
      EXPECT_FALSE(f.resyncing()) << k;  // before the restore no gap has ended
    }
    uavs[a1].step(k, in.law, in.adapt);
  }
}

// Without a gap the re-synchronisation never acts: tree15 flies bit for bit the same with it
// off and with the default; a cut restored with it off flies differently.
TEST(Resync, WithoutAGapTheRunIsTheSameAsWithItOff) {
  const auto with = scenario::load_scenario((kSource / "scenarios/tree15.yaml").string());
  auto off = with;
  off.faults.resync_steps = 0;
  const auto a = sim::run_inprocess(with, scenario::plan_formation(with), "");
  const auto b = sim::run_inprocess(off, scenario::plan_formation(off), "");
  ASSERT_EQ(a.final_samples.size(), b.final_samples.size());
  for (std::size_t i = 0; i < a.final_samples.size(); ++i) {
    EXPECT_EQ(a.final_samples[i].x, b.final_samples[i].x) << i;
    EXPECT_EQ(a.final_samples[i].u, b.final_samples[i].u) << i;
  }
  EXPECT_EQ(tree15_gap("off").faults.resync_steps, 0);
  EXPECT_EQ(tree15_gap("500 ms").faults.resync_steps, 500);
}

namespace {
/// A file with `text`, removed when the test ends.
struct TempFile {
  fs::path path;
  TempFile(const std::string& name, const std::string& text)
      : path(fs::temp_directory_path() / ("wingman-" + name + "-" + std::to_string(::getpid()) + ".yaml")) {
    std::ofstream(path) << text;
  }
  ~TempFile() { fs::remove(path); }
};
}  // namespace

// An operator's live re-parenting (LinkModel::switch_at, what every agent does with RUN_SWITCH)
// is a scenario's `switch` event added during the run: the same leader at every step as the
// scenario with that event `by: operator` in an events file (the replay of `wingman run
// --write-events`), the same "switch" event with cause "operator"; asked for a step already
// passed, it takes the first step not advanced to, and says so.
TEST(Faults, AnOperatorSwitchIsTheScenarioSwitchOfItsStepAndReplaysFromAnEventsFile) {
  const fs::path v7 = kSource / "scenarios/v7.yaml";
  const auto s = scenario::load_scenario(v7.string());
  const TempFile events("operator-events", "# a run's operator events\nevents:\n  - {at: 0.5 s, switch: left3, to: left1, by: operator}\n");
  const auto replay = scenario::load_scenario(v7.string(), {events.path.string()});
  ASSERT_EQ(replay.faults.events.size(), 1u);
  EXPECT_EQ(replay.faults.events[0].cause, "operator");
  const auto left3 = *s.formation.find("left3"), left1 = *s.formation.find("left1"), left2 = *s.formation.find("left2");
  reference::LinkModel::Mode realtime_candidates;  // the agents' candidates in realtime
  realtime_candidates.grandparent_always = true;
  reference::LinkModel live(s, realtime_candidates), sched(replay);
  std::vector<reference::Event> got, want;
  for (std::int64_t k = 0; k <= 1000; ++k) {
    if (k == 200) {
      EXPECT_EQ(live.switch_at(left3, left1, 500, "operator"), 500);
    }
    live.advance(k);
    sched.advance(k);
    for (topology::UavIndex i = 0; i < s.formation.size(); ++i)
      ASSERT_EQ(live.leader(i), sched.leader(i)) << "UAV " << i << " at step " << k;
    EXPECT_EQ(*live.leader(left3), k < 500 ? left2 : left1) << k;
    for (auto& e : live.take_events()) got.push_back(e);
    for (auto& e : sched.take_events()) want.push_back(e);
  }
  ASSERT_EQ(got.size(), 1u);
  ASSERT_EQ(want.size(), 1u);
  for (const auto* e : {&got[0], &want[0]}) {
    EXPECT_EQ(e->kind, "switch");
    EXPECT_EQ(e->step, 500);
    EXPECT_EQ(e->uav, "left3");
    EXPECT_EQ(e->from, "left2");
    EXPECT_EQ(e->to, "left1");
    EXPECT_EQ(e->cause, "operator");
  }
  // Late: step 500 asked for at step 700.
  reference::LinkModel late(s, realtime_candidates);
  for (std::int64_t k = 0; k <= 700; ++k) late.advance(k);
  EXPECT_EQ(late.switch_at(left3, left1, 500, "operator"), 701);
  late.advance(701);
  EXPECT_EQ(*late.leader(left3), left1);
  const auto ev = late.take_events();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].step, 701);
  EXPECT_THROW(late.switch_at(*s.formation.find("lead"), left1, 800, "operator"), std::invalid_argument);

  // An events file's errors name it; an empty list leaves the scenario as it is.
  const TempFile bad("bad-events", "events:\n  - {at: 1 s, switch: left1, to: left3, by: operator}\n");
  try {
    scenario::load_scenario(v7.string(), {bad.path.string()});
    ADD_FAILURE() << "a cycle accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), bad.path.string() + ":2: events[0]: switching left1 to left3 would make a cycle (left3 follows left1)");
  }
  const TempFile none("no-events", "description: none\nevents: []\n");
  EXPECT_FALSE(scenario::load_scenario(v7.string(), {none.path.string()}).faults.configured);
  const TempFile other("other-key", "network: {delay: 1 steps}\nevents: []\n");
  EXPECT_THROW(scenario::load_scenario(v7.string(), {other.path.string()}), std::invalid_argument);
}
