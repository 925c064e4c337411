// wingman/agents/leader_input.h: the one place of an agent that owns "my leader's samples".
//
// It reads the leader's sample topic, checks each message at the boundary (boundary.h: a bad
// one is dropped and counted, never an error), and hands the agent the
// sample its step function uses: in lockstep the leader's sample of exactly that step (waiting
// for it, bounded by --stall-timeout, and reporting credits); in realtime the newest sample held
// (zero-order hold).
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "wingman/agents/boundary.h"
#include "wingman/agents/dds.h"
#include "wingman/agents/options.h"

namespace wingman::agents {

class LeaderInput {
 public:
  /// Subscribes to `leader`'s samples (and, in lockstep, opens its credit topic).
  /// `check_stop` throws Failure when the run must end (a signal, a STOP); it is called in every
  /// wait.
  LeaderInput(Dds& dds, const AgentOptions& o, const scenario::Scenario& s,
              const SampleCodec& codec, std::string me, std::string leader, Notifier& notifier,
              std::function<void()> check_stop, Boundary& boundary);
  ~LeaderInput();
  LeaderInput(const LeaderInput&) = delete;
  LeaderInput& operator=(const LeaderInput&) = delete;

  const std::string& leader() const { return leader_; }
  /// Whether the leader's writer is matched.
  bool matched() const;

  /// Lockstep: whether the sample of the next step is here (takes what DDS holds, never waits).
  bool ready();
  /// Lockstep: the leader's sample of step k, waiting for it (Failure after --stall-timeout of
  /// silence or when the leader is gone). Steps are asked for in order; pop() after use.
  const core::Sample& at(std::int64_t k);
  void pop();

  /// Realtime: takes every message DDS holds, newest wins (gaps allowed), and returns the newest
  /// sample held; waits (bounded) only when none has come yet. The sample's step is the one it
  /// was published for.
  const core::Sample& newest(std::int64_t k);

 private:
  std::optional<std::size_t> take_message();
  bool take();
  bool take_latest();
  void wait(std::int64_t k);
  /// Whether the message just taken is in place: lockstep, exactly the next step; realtime, not
  /// going back and at most kMaxAhead past step k.
  Verdict check_sequence(std::size_t n) const;

  const AgentOptions& o_;
  const SampleCodec& codec_;
  std::string leader_;
  Notifier& notifier_;
  std::function<void()> check_stop_;
  Boundary& boundary_;
  Expect expect_;
  std::string topic_;
  std::int64_t own_ = 0;  ///< realtime: the reader's own step (for kMaxAhead)
  dds::DataReader* reader_ = nullptr;
  std::unique_ptr<CreditReporter> credits_;  ///< lockstep: to the leader
  msg::UavSamples in_;
  std::deque<core::Sample> queue_;
  std::int64_t next_step_ = 0;
  core::Sample held_;
  bool have_ = false;
};

}  // namespace wingman::agents
