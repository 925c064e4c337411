// wingman/sim/links.h: the formation's links over time, the one rule every mode applies.
//
// For every follower and every UAV it may take samples from (scenario::leader_candidates), the
// model knows the newest *usable* sample: the sample of step j on the link c -> i is usable from
// step j + delay(c, i) on, unless the link is cut at step j or the seeded loss drops it
// (`dropped`). A follower then flies, at step k:
//   - on the newest usable sample of its current leader (zero-order hold: a lost or late sample
//     leaves the previous one in use), adapting while its age k - j is at most stale_after;
//   - on that sample with adaptation frozen (core::UavSim::step with adapt false: the loop stays
//     closed, no error is learnt from stale data) while it is older than that;
//   - with no reference (it holds its input, zero at first) before its first sample arrives;
//   - its leader is lost once the newest is older than leader_timeout (or the launcher reports it
//     dead): it switches to the first live UAV of its priority list (its designated leader, the
//     nominal one, its backups in file order) that does not follow it; without one, the
//     scenario's no_leader policy applies (grandparent, hold, end). A leader of higher priority
//     that becomes live again (a restored link) takes over again.
// Realtime (observed mode) with a playout delay P0 > 0 (a jitter buffer): samples arrive in
// bursts, one message per publish period and late by a varying amount, so "the newest usable"
// would be a staircase whose steps vary, and a cascade of MRAC followers amplifies that from
// level to level (measured: a 100-UAV tree blew up within 0.3 s while every sample it flew on
// was fresh). Instead each link plays its leader's trajectory back delayed by P steps: the
// sample of step k - P (the newest held at or before it). P starts at P0; a sample that is not
// there yet when needed raises P to what it takes (the reference halts on the newest, once,
// instead of at every late burst), and P comes back towards P0 by one step in ten while
// samples are ahead (the reference runs 10 % fast). A hole (samples arrive in order, so what is
// missing before a later arrival never comes: a lost message, a cut link restored) is held
// through when short; after a long one P drops back so that the first sample after the hole is
// flown within P0 of its arrival. Liveness (leader_timeout) and freshness
// (stale_after) are judged on the newest arrival, not on the delayed sample.
// Scheduled events (lost, cut, restore, switch) take effect at their step. Everything here is a
// function of the scenario (and of reported losses), so `wingman sim` and every agent of
// `wingman run` lockstep compute the same choices; in realtime, arrivals are reported instead.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "wingman/scenario/scenario.h"
#include "wingman/sim/sim.h"

namespace wingman::sim {

/// Whether the seeded loss drops the sample of step k on the link from -> to (a counter-based
/// draw: the same on every machine and in every process, independent of who asks when).
bool dropped(std::uint64_t seed, const std::string& from, const std::string& to, std::int64_t k,
             double loss);

class LinkModel {
 public:
  /// How a model learns of arrivals and whose choices it makes.
  struct Mode {
    /// Empty: scheduled: every sample of every UAV is assumed sent, arrivals follow from the
    /// schedule, and the choices of every follower are made (in-process and lockstep). Set:
    /// observed, for this follower only (realtime): arrivals are reported with arrived(); the
    /// other followers are taken to fly on their designated leaders.
    std::optional<topology::UavIndex> observed;
    /// Whether a follower may fall back on its nominal grandparent even in a formation without
    /// faults configured (so that it subscribes to it): realtime, where agents can die.
    bool grandparent_always = false;
    /// Observed only: the playout delay P0 [steps] of the jitter buffer described above; 0:
    /// fly on the newest usable sample as soon as it arrives (the scheduled rule).
    std::int64_t playout = 0;
  };
  LinkModel(const scenario::Scenario& s, Mode mode);
  explicit LinkModel(const scenario::Scenario& s);

  /// Moves to step k (0, 1, 2, ... in order): applies the events of step k, updates every
  /// link's newest usable sample and every follower's choice (observed: the observed
  /// follower's links and choice; the others' designated leaders only when an event changes
  /// them). Costs O(links) per step scheduled, O(the follower's candidates) observed.
  void advance(std::int64_t k);
  /// The events since the last call (of advance and lose), in the order they happened.
  std::vector<Event> take_events();

  /// Realtime: the sample of step j from c reached follower i (before advance of the step it
  /// is used at; filtered by the link's cut, loss and delay like scheduled samples).
  void arrived(topology::UavIndex i, topology::UavIndex c, std::int64_t j);
  /// UAV i is gone without a plan (killed, crashed, reported by the launcher): its samples end
  /// after `last_step`; followers drop it at once (their choices of the current step are made
  /// again). Records a "lost" event with `cause`.
  void lose(topology::UavIndex i, std::int64_t last_step, const std::string& cause);

  /// Whether UAV i has left the formation (planned, orphaned or reported) at the current step.
  bool lost(topology::UavIndex i) const { return lost_at_[i] >= 0 && lost_at_[i] <= k_; }
  /// The step from which UAV i is lost; -1 when it is not (yet).
  std::int64_t lost_at(topology::UavIndex i) const { return lost_at_[i]; }
  /// Current leader of follower i (empty for the lead).
  std::optional<topology::UavIndex> leader(topology::UavIndex i) const { return leader_[i]; }
  /// The step of its current leader's sample that follower i uses now; empty: none has come
  /// (it holds its input).
  std::optional<std::int64_t> sample_step(topology::UavIndex i) const;
  /// Whether that sample is fresh (at most stale_after steps old; with a playout: whether the
  /// newest arrival is): it may adapt.
  bool fresh(topology::UavIndex i) const;
  /// Observed with a playout: the current playout delay P of follower i's current leader
  /// [steps] (0 otherwise, or before the first sample).
  std::int64_t playout_delay(topology::UavIndex i) const;
  /// What follower i may take samples from (subscriptions), in priority order.
  const std::vector<topology::UavIndex>& candidates(topology::UavIndex i) const { return cand_[i]; }
  /// Steps at which follower i had no fresh sample (stale, or none yet), so far.
  std::int64_t no_reference_steps(topology::UavIndex i) const { return stale_[i]; }
  /// Whether anything can ever change (faults configured, or a loss reported).
  bool active() const { return active_; }

 private:
  struct Link {
    topology::UavIndex from;
    scenario::LinkSpec spec;
    bool cut = false;
    std::int64_t newest = -1;   ///< newest usable step (-1: none yet)
    std::vector<std::int64_t> pending;  ///< observed: arrived, not usable yet
    std::deque<std::int64_t> held;      ///< observed with a playout: usable steps, increasing
    std::int64_t played = -1;           ///< observed with a playout: the step flown on
    std::int64_t delay = 0;             ///< observed with a playout: P [steps]
  };
  void play(Link& l);
  Link* link(topology::UavIndex i, topology::UavIndex c);
  const Link* link(topology::UavIndex i, topology::UavIndex c) const;
  bool live(const Link& l) const;
  bool playing() const { return mode_.observed.has_value() && mode_.playout > 0; }
  bool follows(topology::UavIndex c, topology::UavIndex i) const;  ///< c's leader chain holds i
  void choose(topology::UavIndex i, std::vector<Event>& out);
  void choose_all();
  /// Step k's arrivals on follower i's links (newest usable sample, the jitter buffer).
  void update_links(topology::UavIndex i, std::int64_t k);

  const scenario::Scenario& s_;
  Mode mode_;
  bool active_;
  std::int64_t k_ = -1;
  std::size_t next_event_ = 0;
  std::vector<std::vector<topology::UavIndex>> cand_;
  std::vector<std::vector<Link>> links_;  ///< per follower, per candidate
  std::vector<std::optional<topology::UavIndex>> leader_, designated_;
  std::vector<std::int64_t> lost_at_, stale_;
  std::vector<std::string> lost_cause_;
  std::vector<bool> scheduled_;  ///< a scheduled switch of this follower took effect this step
  std::vector<Event> events_;
};

/// Canonical order of a run's events: by step, then kind (lost, cut, restored, switch), then
/// the UAV's place in the topological order. Both the simulator and the monitor sort with it.
void sort_events(const scenario::Scenario& s, std::vector<Event>& events);

/// Puts the run's events (sorted), the final leaders, losses and no-reference counts of the
/// model into `info` (what summary.json and the final table show).
void fill_links(const scenario::Scenario& s, const LinkModel& m, std::vector<Event> events,
                RunInfo& info);

}  // namespace wingman::sim
