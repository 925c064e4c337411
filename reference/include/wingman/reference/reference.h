// wingman/reference/reference.h: the reference rule: which sample a follower flies on, from
// which leader, after which events. One rule for `wingman sim` (every follower in one process),
// each agent of `wingman run` (its own follower, lockstep or realtime) and the monitor (which
// learns the outcome from the agents' records). Pure: no DDS, no logging, no files; the samples
// come through SampleSource.
//
// Definitions. Steps k = 0, 1, ..., N of dt. Follower i may take samples from its candidates
// (scenario::leader_candidates: its nominal leader, its backups, the targets of its scheduled
// switches, a grandparent). The link c -> i has a delay d(c, i) [steps], a loss p(c, i) and the
// scenario's seed; a scheduled event may cut it.
//   - Usable sample: the sample of c's step j arrives at i at step j + d(c, i); it is usable
//     unless c has left the formation at or before step j, the link is cut at step j + d, or
//     the seeded draw drops it (dropped(seed, c, i, j, p): the same draw in every process).
//   - Newest: n_c(k), the newest usable step of c at step k (-1: none yet).
//   - Live: c is live for i at step k when c has not left and k - n_c(k) <= leader_timeout
//     (before its first sample, as if silent since before step 0).
//   - Fresh: k - n_l(k) <= stale_after for the current leader l.
//
// The sample flown. At step k follower i flies on the sample of step j = n_l(k) of its current
// leader l (a zero-order hold: a lost or late sample leaves the previous one in use):
//   - fresh: the law adapts (core::UavSim::step with adapt true);
//   - not fresh: the law runs on that sample with adaptation frozen (the loop stays closed, no
//     error is learnt from stale data);
//   - no sample yet: no reference, it holds its input (zero at first).
// A sample of the current step k (no delay) is used as the source gives it; an older one is
// copied once and kept while in use (FollowerReference's cache, keyed by (leader, step)): a
// hold on a silent leader may outlast what the sources keep.
//
// The reference at step k (network: predict: model | hold, default hold). With model, the law
// runs on the sample flown propagated to step k (dead reckoning, as distributed simulation
// extrapolates every entity between updates, IEEE 1278 DIS), with what the follower may know of
// l: l's nominal channel models (A, B of l's airframe, what the follower's design is built on;
// not l's true plant, not its disturbance), l's applied input u_j (each sample carries it), held
// over j .. k - 1, and a residual r: what the nominal model did not explain between the two
// latest samples flown of l, j' < j (l's disturbance, which its own input cancels, and its model
// error), r = (x_j - Phi^g x_j' - Psi_g u_j') / g, g = j - j' (none before the second sample or
// after a switch). Per channel, with the simulator's discretisation (classical RK4 over each
// step, the input held: exact for a linear plant), h = min(k - j, H), H = leader_timeout + D:
//   x_hat(k) = Phi^h x_j + Psi_h u_j + S_h r,
//   Psi_h = sum_{m=0}^{h-1} Phi^m Gamma,   S_h = sum_{m=0}^{h-1} Phi^m,
//   Phi = I + (dt A) + (dt A)^2/2 + (dt A)^3/6 + (dt A)^4/24,
//   Gamma = dt (I + (dt A)/2 + (dt A)^2/6 + (dt A)^3/24) B,
// and the reference is (t_k, x_hat(k), u_j) (core::LeaderPredictor: tables of Phi^h, Psi_h and
// S_h for h = 0 .. H). A sample of step k is used as it is (h = 0: the same bits as with hold).
// A sample older than H is extrapolated by H steps and stays there. Freshness, liveness and the
// choice of the leader do not depend on it. Hold is the default because dead reckoning with the
// input held amplifies a leader's fast transients (its gain exceeds one where the input changes
// within the horizon), and a cascade multiplies that level by level: chain5_delay diverges with
// model (docs/performance.md#dead-reckoning).
//
// Buffer depth. The sources keep D_keep = leader_timeout + D + 2 steps of each candidate
// (LinkModel::depth): D the largest delay of any link (realtime: at least the playout P0).
// Every sample a follower can switch to or advance to is within that reach.
//
// The leader (failover). Its priority list is: its designated leader (the nominal one, or the
// target of its latest scheduled switch), the nominal one, its backups in file order. Its
// leader at step k is the first live UAV of that list whose own leader chain does not hold i
// (no cycles). Without one, the scenario's no_leader policy applies: grandparent (up the chain
// of the designated leader, as it was when it was lost, to the lead: the first live one not
// following i), hold (stay on the current leader and its last sample), end (unless the current
// leader is still live, i leaves the formation: a "lost" event, cause "orphaned"). A leader of
// higher priority that becomes live again (a restored link) takes over again.
//
// Events, in effect at their step (reported in sort_events order):
//   - lost (scheduled): the UAV leaves at that step: no sample of it from that step on, it is
//     no longer live, its followers choose again at once;
//   - lost (reported: LinkModel::lose, a killed agent): the same, from the step after the last
//     one it is known to have computed;
//   - cut / restored: the link's samples arriving from that step on are dropped / usable again;
//   - switch (scheduled): the follower's designated leader becomes the target, which comes
//     first in its priority list from that step on; an operator's live re-parenting
//     (RUN_SWITCH, LinkModel::switch_at) is the same event added while the run goes on, at its
//     step or, when a process takes it after that step, at the first step it has not computed;
//   - switch (made by the rule): the leader changed; its cause is the old leader's loss
//     ("lost: ..."), its cut link ("cut"), its silence ("silent"), the schedule ("scheduled"),
//     the operator ("operator": a live re-parenting, or its replay, `by: operator`), or a
//     leader of higher priority live again ("restored").
//
// Re-synchronisation (after the sample is chosen: it acts on whatever sample the rule above
// gives, held or propagated). A gap ends at step k when follower i flew on a reference before
// and now has a sample, and either its leader differs from the one it flew on last (a
// failover, a scheduled switch, a leader of higher priority restored) or the last reference it
// flew on was not fresh and this one is (a restored link, a leader resuming after silence). At
// the end of a gap the reference does not jump to the live sample s(k) = (x_s(k), u_s(k)): it
// starts from where the follower is and moves to the live sample as a first-order lag of time
// constant tau = resync (scenario `network: {resync: ...}`, default 5 s; `off`: the old jump),
// in steps T = tau / dt:
//   at the gap's end k0:  d_x(k0) = x_i(k0) - x_s(k0)     (x_i: the follower's own state)
//                         d_u(k0) = u_r(k0 - 1) - u_s(k0)  (u_r: the input part of the last
//                                                           reference flown)
//   after it:             d(k) = (1 - 1/T) d(k - 1)
//   flown:                r(k) = (x_s(k) + d_x(k), u_s(k) + d_u(k))
// until every state of d_x is within the scenario's tolerance (|d_x[s]| <= tolerance[s]); then
// d = 0 and the follower flies on the live sample again. The tracking error x_i - r starts at
// zero and the adaptive law keeps adapting (the freshness rule above still decides): it learns
// from an error as small as the follower's own lag behind a reference that moves at most
// |d| / tau, not from everything the gap hid (with adaptation frozen instead, a frozen law's
// steady error can stay above any threshold for good: docs/performance.md#re-synchronisation).
// A new gap's end during a re-synchronisation starts again from the follower's state. A
// follower's first sample is no gap's end: before it there was no reference to continue.
//
// Re-parenting. When the leader differs from the one the follower's controller is planned for,
// the controller is planned again against the new leader with the follower's own controller
// kind (the kind of the plan it was built with, `wingman sim --controller` included:
// scenario::plan_uav_against), and core::UavSim::reparent carries its state, its last input and
// the gains that do not depend on the leader over. The kind never changes on a re-parenting
// (core rejects a plan of another kind).
//
// Tracking, and the fallback of a departed leader. A follower is tracked (its error, converged,
// summary.json) against its current leader's sample of the same step k; once that leader has
// left the formation, against the leader's last recorded sample (all the monitor has of it). In
// realtime, where the leader's sample of step k may not have arrived, against the reference at
// step k (the sample flown, predicted with predict: model; before the first: the newest held).
//
// Realtime (an observed model: arrivals are reported, LinkModel::arrived). With a playout delay
// P0 > 0 (a jitter buffer): samples arrive in bursts, one message per publish period and late
// by a varying amount, so "the newest usable" would be a staircase whose steps vary, and a
// cascade of MRAC followers amplifies that from level to level
// (docs/performance.md#realtime-jitter-buffer). Instead each link plays its
// leader's trajectory back delayed by P steps: the sample of step k - P (the newest held at or
// before it). P starts at P0; a sample that is not there yet when needed raises P to what it
// takes (the reference halts on the newest, once, instead of at every late burst), and P comes
// back towards P0 by one step in ten while samples are ahead (the reference runs 10 % fast). A
// hole (samples arrive in order, so what is missing before a later arrival never comes: a lost
// message, a cut link restored) is held through when short; after a long one P drops back so
// that the first sample after the hole is flown within P0 of its arrival. Liveness
// (leader_timeout) and freshness (stale_after) are judged on the newest arrival, not on the
// delayed sample.
//
// Determinism. Scheduled (in process and lockstep), every choice is a function of the scenario
// and of the reported losses, so `wingman sim` and every agent compute the same choices and
// the runs are byte-identical; the monitor applies the agents' reported events (ReportedLinks).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "wingman/core/predict.h"
#include "wingman/core/uav.h"
#include "wingman/reference/event.h"
#include "wingman/reference/links.h"
#include "wingman/scenario/scenario.h"

namespace wingman::reference {

/// Where a follower's samples come from: the in-process simulator's history, an agent's
/// LeaderInput, the monitor's records. Pointers stay valid until the next call on the source
/// (or longer where the source says so); null: not held.
class SampleSource {
 public:
  virtual ~SampleSource() = default;
  /// UAV c's sample of step j.
  virtual const core::Sample* at(topology::UavIndex c, std::int64_t j) const = 0;
  /// UAV c's newest sample held.
  virtual const core::Sample* newest(topology::UavIndex c) const = 0;
  /// UAV c's newest recorded sample (what its followers are tracked against once it has left).
  virtual const core::Sample* last_recorded(topology::UavIndex c) const = 0;
};

/// What follower i is tracked against at step k when its current leader is `l` (`gone`: l has
/// left the formation by step k): l's sample of step k, or once l has gone, l's last recorded
/// sample. Null when the source holds neither.
const core::Sample* tracked_against(topology::UavIndex l, std::int64_t k, bool gone,
                                    const SampleSource& src);

/// One follower's side of the rule: the leader its controller is planned for, the re-plan when
/// the link model's leader changes, and the sample it flies on (with the cache of the one in
/// use). The link model makes the choices (shared by every follower in process).
class FollowerReference {
 public:
  /// Follower i of `m`'s scenario, whose controller is built from `plan` (its kind is kept
  /// through every re-parenting). `m` must outlive this. Throws std::invalid_argument for the
  /// lead or a plan without channels.
  FollowerReference(const LinkModel& m, topology::UavIndex i, const core::UavConfig& plan);
  FollowerReference(const FollowerReference&) = delete;  // by_uav_ points into predictors_
  FollowerReference(FollowerReference&&) = default;

  /// After m.advance(k) (and any m.lose): when m's leader of i is not the one the controller is
  /// planned for, the plan against the new leader with the same controller kind
  /// (scenario::plan_uav_against), and that leader becomes the planned one: re-parent with it
  /// (core::UavSim::reparent). Empty when nothing changed. Throws what plan_uav_against throws.
  std::optional<core::UavConfig> reparent() {
    const auto l = m_.leader(i_);
    if (!l || *l == planned_for_) return std::nullopt;  // every step but a switch's: inline
    return plan_against(*l);
  }
  /// The leader the controller is planned for.
  topology::UavIndex planned_for() const { return planned_for_; }

  struct Input {
    const core::Sample* law = nullptr;    ///< what the law runs on (null: no sample: hold)
    bool adapt = false;                   ///< whether the law adapts (the sample is fresh)
    const core::Sample* track = nullptr;  ///< what it is tracked against (null: nothing yet)
  };
  /// Step k (after reparent()): the sample of m's sample_step of the current leader, from the
  /// cache or `src`, propagated to step k (predict: model; "The reference at step k" above),
  /// then re-synchronised after a gap ("Re-synchronisation": `own` is the follower itself before
  /// its step k, whose state x_k a gap's end starts from). Valid until the next call (and
  /// `src`'s pointers' validity); `track` is the leader's sample, not the re-synchronised
  /// reference. Scheduled, a sample that `src` does not hold is an internal error
  /// (std::logic_error: the source kept less than LinkModel::depth); observed (realtime), the
  /// follower holds instead.
  Input input(std::int64_t k, const SampleSource& src, const core::UavSim& own);
  /// Whether the reference is being re-synchronised (it differs from the sample chosen).
  bool resyncing() const { return resyncing_; }
  /// Steps flown on a re-synchronised reference so far.
  std::int64_t resync_steps() const { return resync_steps_; }

 private:
  std::optional<core::UavConfig> plan_against(topology::UavIndex leader);
  /// The sample flown: l's sample of m's sample_step (null: none), from the cache or `src`.
  const core::Sample* flown(std::int64_t k, topology::UavIndex l, const SampleSource& src);
  /// The reference at step k: `flown` propagated to k by l's predictor (predict: model), or
  /// `flown` itself (a sample of step k, predict: hold, no sample).
  const core::Sample* at_step(std::int64_t k, topology::UavIndex l, const core::Sample* flown);

  const LinkModel& m_;
  topology::UavIndex i_;
  core::ControllerKind kind_;
  topology::UavIndex planned_for_;
  core::Sample in_use_;                                   ///< copy of the sample in use
  std::pair<topology::UavIndex, std::int64_t> in_use_key_{0, -1};  ///< its (leader, step)
  /// predict: model, links active: one predictor per airframe of the candidates, and per UAV
  /// the one of its airframe (empty: no prediction).
  std::map<std::string, core::LeaderPredictor> predictors_;
  std::vector<const core::LeaderPredictor*> by_uav_;
  core::Sample predicted_;  ///< the reference at the current step, when predicted
  /// The residual's state: the last sample flown (of last_leader_) and the residual from the
  /// one before it.
  std::optional<core::Sample> last_flown_;
  topology::UavIndex last_leader_ = 0;
  core::UavStateVector residual_;
  bool has_residual_ = false;

  /// The re-synchronisation step on the sample chosen (`in.law` not null): starts, decays or
  /// ends the offset and points `in.law` at resynced_ while it is in effect.
  void resync(topology::UavIndex l, bool fresh, const core::UavSim& own, Input& in);
  double resync_decay_;                ///< 1 - 1/T (T the time constant [steps]); 0: off
  bool flown_ = false;                 ///< a reference was flown before
  bool last_fresh_ = false;            ///< ... and it was fresh
  topology::UavIndex resync_leader_ = 0; ///< ... the leader it came from
  core::UavInputVector last_u_;        ///< ... its input part
  bool resyncing_ = false;
  std::int64_t resync_steps_ = 0;
  core::UavStateVector offset_x_;      ///< d_x
  core::UavInputVector offset_u_;      ///< d_u
  core::Sample resynced_;              ///< the sample chosen plus the offset
};

/// What a run's links came to, as summary.json and the final table show them.
struct Outcome {
  std::vector<Event> events;  ///< in sort_events order
  /// The rest is empty when the links could not change (no faults configured, nothing
  /// happened). Per UAV (formation index): the id of the leader it ended on ("" for the lead).
  std::vector<std::string> final_leader;
  std::vector<std::int64_t> lost_at;             ///< per UAV: its lost step (-1: flew to the end)
  std::vector<std::int64_t> no_reference_steps;  ///< per UAV: steps without a fresh sample
};

/// The outcome of a run whose choices `m` made, with the run's events (any order).
Outcome outcome(const scenario::Scenario& s, const LinkModel& m, std::vector<Event> events);

/// The links as the monitor learns them: each follower's reported events (its switches, its
/// loss) and counts, and the launcher's notices of UAVs lost without a plan.
class ReportedLinks {
 public:
  explicit ReportedLinks(const scenario::Scenario& s);
  /// An event reported by UAV i (e.uav is i's id). Throws std::invalid_argument for a switch to
  /// a UAV not in the formation.
  void report(topology::UavIndex i, const Event& e);
  /// UAV i is lost without a plan from step `step` on (the launcher's notice); returns the
  /// "lost" event recorded, with `cause`.
  const Event& lose(topology::UavIndex i, std::int64_t step, const std::string& cause);
  /// Follower i's count of steps without a fresh sample, as its agent reports it.
  void no_reference_steps(topology::UavIndex i, std::int64_t n) { no_reference_[i] = n; }

  /// Follower i's leader at step k: its nominal one, then the targets of its switches.
  topology::UavIndex leader_at(topology::UavIndex i, std::int64_t k) const;
  /// Follower i's newest leader (as of the last switch reported).
  topology::UavIndex leader(topology::UavIndex i) const { return leaders_[i].back().second; }
  /// The step UAV i left at (-1: flying, as far as reported).
  std::int64_t lost_at(topology::UavIndex i) const { return lost_at_[i]; }
  /// Whether UAV i has left by step k.
  bool absent(topology::UavIndex i, std::int64_t k) const {
    return lost_at_[i] >= 0 && k >= lost_at_[i];
  }
  /// Every event so far, in the order reported.
  const std::vector<Event>& events() const { return events_; }
  /// The run's outcome (what `outcome` gives in process, for a run whose agents reported all).
  Outcome outcome() const;

 private:
  const scenario::Scenario& s_;
  std::vector<Event> events_;
  std::vector<std::int64_t> lost_at_, no_reference_;
  /// Per follower: (step, leader) from its nominal leader on, one entry per reported switch.
  std::vector<std::vector<std::pair<std::int64_t, topology::UavIndex>>> leaders_;
};

}  // namespace wingman::reference
