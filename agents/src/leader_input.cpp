#include "leader_input.h"

#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <algorithm>

#include "wingman/runtime/process.h"
#include "wingman/core/ring_queue.h"

namespace wingman::agents {

namespace {
using Clock_t = std::chrono::steady_clock;
using eprosima::fastrtps::types::ReturnCode_t;
}  // namespace

struct LeaderInput::Source {
  topology::UavIndex index = 0;
  std::string id;
  std::string topic;                        ///< wingman/sample/<id>
  dds::DataReader* reader = nullptr;        ///< null: a standby source not subscribed to yet
  std::unique_ptr<CreditReporter> credits;  ///< lockstep
  /// Realtime: the samples taken, decoded (steps increasing, gaps where messages were lost).
  core::RingQueue<core::Sample> samples;
  /// Lockstep: the messages taken, as DDS delivered them (consecutive steps, oldest first); a
  /// step is decoded when it is asked for (at). Decoding every step into a 648-byte Sample
  /// would hold one per step of the link model's reach per leader, each first-touched (page
  /// faults) and copied twice a step (docs/performance.md#page-faults).
  struct Held {
    std::vector<double> values;
    std::int64_t first = 0;  ///< step of values' first block
    std::int64_t last = 0;   ///< step of its last block
  };
  core::RingQueue<Held> held;
  std::vector<std::vector<double>> spare;   ///< emptied Held::values, kept for their capacity
  core::Sample recorded;                    ///< newest recorded step taken
  bool has_recorded = false;
  std::int64_t next = 0;                    ///< the step its next message must start at (lockstep),
                                            ///< or start from at least (realtime)
  std::int64_t taken = -1;                  ///< newest step taken
};

LeaderInput::LeaderInput(Dds& dds, const AgentOptions& o, const scenario::Scenario& s,
                         const SampleCodec& codec, topology::UavIndex me,
                         const std::vector<topology::UavIndex>& sources,
                         const std::vector<topology::UavIndex>& standby, Notifier& notifier,
                         std::function<void()> check_stop, Boundary& boundary)
    : dds_(dds), o_(o), s_(s), codec_(codec), me_(me), notifier_(notifier), check_stop_(std::move(check_stop)),
      boundary_(boundary), expect_{&codec, s.dt, s.steps} {
  const std::string& my_id = s.formation.uav(me).id;
  for (auto c : sources) {
    auto src = std::make_unique<Source>();
    src->index = c;
    src->id = s.formation.uav(c).id;
    src->topic = sample_topic(src->id);
    const bool later = o.clock == Clock::kRealtime && std::find(standby.begin(), standby.end(), c) != standby.end();
    if (!later) src->reader = dds.sample_reader(src->id, o.clock, &notifier_);
    // Our credits for c's samples, on our own topic wingman/consumed/<c>/<me> (only we may
    // write it; only c reads it).
    if (o.clock == Clock::kLockstep)
      src->credits = std::make_unique<CreditReporter>(dds.consumed_writer(src->id, my_id), my_id,
                                                      src->id, s.steps, codec.max_batch(s.record_every));
    sources_.push_back(std::move(src));
  }
}

LeaderInput::~LeaderInput() = default;

std::vector<std::string> LeaderInput::unmatched() const {
  std::vector<std::string> out;
  for (const auto& src : sources_) {
    if (!src->reader) continue;  // standby, not subscribed to yet
    dds::SubscriptionMatchedStatus sub;
    src->reader->get_subscription_matched_status(sub);
    if (sub.current_count < 1) out.push_back(src->id);
  }
  return out;
}

LeaderInput::Source* LeaderInput::find(topology::UavIndex c) const {
  for (const auto& src : sources_)
    if (src->index == c) return src.get();
  return nullptr;
}

Verdict LeaderInput::check_sequence(const Source& src, std::size_t n) const {
  const std::int64_t first = in_.first_step(), last = first + static_cast<std::int64_t>(n) - 1;
  const auto where = [&] {
    return "steps " + std::to_string(first) + ".." + std::to_string(last) + ", expected " +
           (o_.clock == Clock::kLockstep ? "" : "from ") + "step " + std::to_string(src.next);
  };
  if (o_.clock == Clock::kLockstep ? first != src.next : first < src.next)
    return {first < src.next ? "going back" : "sequence", where()};
  if (o_.clock == Clock::kRealtime && last > own_ + kMaxAhead)
    return {"too far ahead", where() + ", at most " + std::to_string(kMaxAhead) +
                                 " steps past this UAV's step " + std::to_string(own_)};
  return {};
}

std::optional<std::size_t> LeaderInput::take_message(Source& src) {
  if (!src.reader) return std::nullopt;  // standby, not subscribed to yet
  dds::SampleInfo info;
  for (;;) {  // bad messages are dropped here: the next one is tried
    if (src.reader->take_next_sample(&in_, &info) != ReturnCode_t::RETCODE_OK) return std::nullopt;
    if (!info.valid_data) return 0;
    boundary_.check_matched(src.topic, src.reader);
    Verdict v = check_samples(in_, src.id, expect_);
    if (!v && !boundary_.from_writer(src.topic, info)) continue;
    if (!v) v = check_sequence(src, in_.values().size() / in_.stride());
    if (v) {
      boundary_.reject(src.topic, info, v);
      continue;
    }
    boundary_.accept(src.topic, info);
    return in_.values().size() / in_.stride();
  }
}

bool LeaderInput::take(Source& src) {
  const auto n = take_message(src);
  if (!n) return false;
  if (*n == 0) return true;
  // take_message checked that the message starts at src.next. Its newest recorded step is
  // decoded now (what last_recorded answers, the same as if every step were decoded on taking),
  // the others when they are asked for (at).
  for (std::int64_t i = static_cast<std::int64_t>(*n) - 1; i >= 0; --i)
    if (s_.recorded(src.next + i)) {
      codec_.read(in_.values(), static_cast<std::size_t>(i), src.next + i, src.recorded);
      src.has_recorded = true;
      break;
    }
  Source::Held& h = src.held.emplace_back();
  h.values.swap(in_.values());  // no copy: in_ gets a spare buffer to deserialize into
  if (!src.spare.empty()) {
    in_.values().swap(src.spare.back());
    src.spare.pop_back();
  }
  h.first = src.next;
  h.last = src.next + static_cast<std::int64_t>(*n) - 1;
  src.next += static_cast<std::int64_t>(*n);
  src.taken = src.next - 1;
  if (src.credits) src.credits->taken(src.taken, *n);
  return true;
}

bool LeaderInput::take_any(Source& src, reference::LinkModel* model) {
  const auto n = take_message(src);
  if (!n) return false;
  // take_message checked that the message does not go back (gaps are allowed: newest wins).
  for (std::size_t i = 0; i < *n; ++i) {
    const std::int64_t step = in_.first_step() + static_cast<std::int64_t>(i);
    core::Sample& x = src.samples.emplace_back();
    codec_.read(in_.values(), i, step, x);
    if (s_.recorded(step)) {
      src.recorded = x;
      src.has_recorded = true;
    }
    src.taken = step;
    src.next = step + 1;
    if (model) model->arrived(me_, src.index, step);
  }
  return true;
}

void LeaderInput::poll(std::int64_t k) {
  for (auto& src : sources_)
    while (src->taken < k && take(*src)) {
    }
}

void LeaderInput::wait(topology::UavIndex c, std::int64_t k, std::chrono::seconds patience,
                       const std::function<bool()>& moot) {
  Source* src = find(c);
  if (!src) throw Failure(fmt::format("internal: no subscription to UAV {}", s_.formation.uav(c).id));
  const auto deadline = Clock_t::now() + patience;
  for (;;) {
    // Every source, not only c: a candidate whose messages came while we waited here must be
    // taken (and credited) too. Taking only c deadlocks a chain when a delivery comes late (a
    // repair): a follower waits for one candidate while another waits for that follower's credit
    // (docs/performance.md#lockstep-deadlock-on-a-late-repair).
    poll(k);
    if (src->taken >= k || moot()) return;
    check_stop_();
    if (moot()) return;
    if (Clock_t::now() > deadline)
      throw Failure(fmt::format("no sample from UAV {} for {} s (waiting for step {})", src->id,
                                patience.count(), k));
    notifier_.wait_for(kIdleWait);
  }
}

void LeaderInput::subscribe_standby(const std::string& why) {
  standby_subscribed_ = true;
  for (auto& src : sources_) {
    if (src->reader) continue;
    src->reader = dds_.sample_reader(src->id, o_.clock, &notifier_);
    src->samples.reserve(reserve_);
    spdlog::info("subscribed to standby leader {} ({})", src->id, why);
  }
}

void LeaderInput::poll_realtime(reference::LinkModel& model, std::int64_t own) {
  own_ = own;
  if (!standby_subscribed_) {
    const auto& nominal = s_.formation.uav(me_).leader;
    if (nominal && model.lost(*nominal))
      subscribe_standby("leader " + s_.formation.uav(*nominal).id + " lost");
    else if (const auto used = model.sample_step(me_); used && own - *used > s_.faults.leader_timeout)
      subscribe_standby("reference older than the leader timeout");
  }
  for (auto& src : sources_)
    while (take_any(*src, &model)) {
    }
}

const core::Sample* LeaderInput::decoded(const Source& src, std::int64_t j) const {
  for (std::size_t m = src.held.size(); m-- > 0;) {  // newest first: j is usually in the last
    const Source::Held& h = src.held[m];
    if (j > h.last) return nullptr;
    if (j < h.first) continue;
    if (scratch_of_ != &src) {  // the scratch samples are one source's
      for (core::Sample& x : scratch_) x.step = -1;
      scratch_of_ = &src;
    }
    for (const core::Sample& x : scratch_)  // the law's and the tracking's sample: one step
      if (x.step == j) return &x;
    core::Sample& x = scratch_[next_scratch_];
    next_scratch_ = (next_scratch_ + 1) % scratch_.size();
    codec_.read(h.values, static_cast<std::size_t>(j - h.first), j, x);
    return &x;
  }
  return nullptr;
}

const core::Sample* LeaderInput::at(topology::UavIndex c, std::int64_t j) const {
  const Source* src = find(c);
  if (!src) return nullptr;
  if (!src->held.empty()) return decoded(*src, j);
  if (src->samples.empty()) return nullptr;
  // Consecutive steps (in realtime until a message is lost): step j sits at j - front. One
  // lookup per step and follower, not a search over the batches
  // (docs/performance.md#idle-wake-ups).
  const std::int64_t front = src->samples.front().step;
  if (j < front || j > src->samples.back().step) return nullptr;
  const auto at = static_cast<std::size_t>(j - front);
  if (at < src->samples.size() && src->samples[at].step == j) return &src->samples[at];
  std::size_t lo = 0, hi = src->samples.size();  // the first held step >= j
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (src->samples[mid].step < j) lo = mid + 1;
    else hi = mid;
  }
  return lo < src->samples.size() && src->samples[lo].step == j ? &src->samples[lo] : nullptr;
}

const core::Sample* LeaderInput::newest(topology::UavIndex c) const {
  const Source* src = find(c);
  if (!src) return nullptr;
  if (!src->held.empty()) return decoded(*src, src->held.back().last);
  return !src->samples.empty() ? &src->samples.back() : nullptr;
}

const core::Sample* LeaderInput::last_recorded(topology::UavIndex c) const {
  const Source* src = find(c);
  return src && src->has_recorded ? &src->recorded : nullptr;
}

void LeaderInput::reserve(std::size_t steps) {
  reserve_ = steps;
  for (auto& src : sources_)
    if (src->reader) src->samples.reserve(steps);
}

void LeaderInput::trim(std::int64_t from) {
  for (auto& src : sources_) {
    while (src->samples.size() > 1 && src->samples.front().step < from) src->samples.pop_front();
    while (src->held.size() > 1 && src->held.front().last < from) {  // the newest message stays
      src->held.front().values.clear();
      src->spare.push_back(std::move(src->held.front().values));
      src->held.pop_front();
    }
  }
}

void LeaderInput::hello() {
  for (auto& src : sources_)
    if (src->credits) src->credits->hello();
}

void LeaderInput::finish() {
  for (auto& src : sources_)
    if (src->credits && src->taken >= 0) src->credits->finish(src->taken);
}

}  // namespace wingman::agents
