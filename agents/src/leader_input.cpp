#include "wingman/agents/leader_input.h"

#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <spdlog/fmt/fmt.h>

#include "wingman/agents/runtime.h"

namespace wingman::agents {

namespace {
using Clock_t = std::chrono::steady_clock;
using eprosima::fastrtps::types::ReturnCode_t;
}  // namespace

LeaderInput::LeaderInput(Dds& dds, const AgentOptions& o, const scenario::Scenario& s,
                         const SampleCodec& codec, std::string me, std::string leader,
                         Notifier& notifier, std::function<void()> check_stop, Boundary& boundary)
    : o_(o), codec_(codec), leader_(std::move(leader)), notifier_(notifier),
      check_stop_(std::move(check_stop)), boundary_(boundary), expect_{&codec, s.dt, s.steps},
      topic_(sample_topic(leader_)) {
  reader_ = dds.sample_reader(leader_, o.clock, &notifier_);
  if (o.clock == Clock::kLockstep)
    credits_ = std::make_unique<CreditReporter>(dds.consumed_writer(leader_, me), me, leader_,
                                                s.steps);
}

LeaderInput::~LeaderInput() = default;

bool LeaderInput::matched() const {
  dds::SubscriptionMatchedStatus sub;
  reader_->get_subscription_matched_status(sub);
  return sub.current_count >= 1;
}

Verdict LeaderInput::check_sequence(std::size_t n) const {
  const std::int64_t first = in_.first_step(), last = first + static_cast<std::int64_t>(n) - 1;
  const auto where = [&] {
    return "steps " + std::to_string(first) + ".." + std::to_string(last) + ", expected " +
           (o_.clock == Clock::kLockstep ? "" : "from ") + "step " + std::to_string(next_step_);
  };
  if (o_.clock == Clock::kLockstep ? first != next_step_ : first < next_step_)
    return {first < next_step_ ? "going back" : "sequence", where()};
  if (o_.clock == Clock::kRealtime && last > own_ + kMaxAhead)
    return {"too far ahead", where() + ", at most " + std::to_string(kMaxAhead) +
                                 " steps past this UAV's step " + std::to_string(own_)};
  return {};
}

std::optional<std::size_t> LeaderInput::take_message() {
  dds::SampleInfo info;
  for (;;) {  // bad messages are dropped here: the next one is tried
    if (reader_->take_next_sample(&in_, &info) != ReturnCode_t::RETCODE_OK) return std::nullopt;
    if (!info.valid_data) return 0;
    boundary_.check_matched(topic_, reader_);
    Verdict v = check_samples(in_, leader_, expect_);
    if (!v && !boundary_.from_writer(topic_, info)) continue;
    if (!v) v = check_sequence(in_.values().size() / in_.stride());
    if (v) {
      boundary_.reject(topic_, info, v);
      continue;
    }
    boundary_.accept(topic_, info);
    return in_.values().size() / in_.stride();
  }
}

bool LeaderInput::take() {
  const auto n = take_message();
  if (!n) return false;
  if (*n == 0) return true;
  if (in_.first_step() != next_step_)
    throw Failure(fmt::format("leader {} sent step {}, expected step {}", leader_, in_.first_step(),
                              next_step_));
  for (std::size_t i = 0; i < *n; ++i) {
    codec_.read(in_.values(), i, next_step_, queue_.emplace_back());
    ++next_step_;
  }
  if (credits_) credits_->taken(next_step_ - 1, *n);
  return true;
}

bool LeaderInput::take_latest() {
  const auto n = take_message();
  if (!n) return false;
  if (*n == 0) return true;
  const std::int64_t step = in_.first_step() + static_cast<std::int64_t>(*n - 1);
  codec_.read(in_.values(), *n - 1, step, held_);
  have_ = true;
  next_step_ = step + 1;
  return true;
}

void LeaderInput::wait(std::int64_t k) {
  const auto deadline = Clock_t::now() + o_.stall_timeout;
  while (o_.clock == Clock::kLockstep ? !take() : !take_latest()) {
    check_stop_();
    dds::LivelinessChangedStatus live;
    reader_->get_liveliness_changed_status(live);
    if (live.not_alive_count > 0 && live.alive_count == 0)
      throw Failure("leader " + leader_ + " is gone (its DDS writer is no longer alive)");
    if (Clock_t::now() > deadline)
      throw Failure(fmt::format("no sample from leader {} for {} s (waiting for step {})", leader_,
                                o_.stall_timeout.count(), k));
    notifier_.wait_for(std::chrono::milliseconds(20));
  }
}

bool LeaderInput::ready() {
  while (queue_.empty() && take()) {
  }
  return !queue_.empty();
}

const core::Sample& LeaderInput::at(std::int64_t k) {
  while (queue_.empty()) wait(k);
  return queue_.front();
}

void LeaderInput::pop() { queue_.pop_front(); }

const core::Sample& LeaderInput::newest(std::int64_t k) {
  own_ = k;
  while (take_latest()) {
  }
  if (!have_) wait(k);
  return held_;
}

}  // namespace wingman::agents
