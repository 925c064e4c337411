#include "pace.h"

#include <sys/resource.h>
#include <time.h>

#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <spdlog/fmt/fmt.h>

#include <cmath>
#include <limits>

namespace wingman::agents {

namespace {
const auto kOk = eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;

/// Sleeps until `t` on CLOCK_MONOTONIC (libstdc++'s steady_clock), by an absolute deadline: a
/// relative sleep (std::this_thread::sleep_until) computes its length first, and a preemption
/// between that and the system call adds to the lag. Returns early on a signal.
void sleep_until(RealtimePace::Clock::time_point t) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
}

rusage self_usage() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return u;
}
}  // namespace

std::int64_t chunk_steps(const AgentOptions& o, double dt) {
  const double step_wall = dt / o.rate;  // wall seconds per step
  return static_cast<std::int64_t>(
      std::clamp(std::floor(1.0 / (o.publish_rate * step_wall)), 1.0, static_cast<double>(kMaxBatch)));
}

std::int64_t playout_steps(const AgentOptions& o, double dt) {
  if (o.playout_ms < 0) return 4 * chunk_steps(o, dt);
  return static_cast<std::int64_t>(std::llround(o.playout_ms * 1e-3 * o.rate / dt));
}

std::chrono::milliseconds realtime_record_period(std::size_t uavs) {
  return std::max(std::chrono::milliseconds(100), std::chrono::milliseconds(2 * static_cast<long>(uavs)));
}

RealtimePace::RealtimePace(const AgentOptions& o, double dt, std::int64_t steps)
    : step_wall_(dt / o.rate), every_(chunk_steps(o, dt)) {
  lags_ms_.reserve(static_cast<std::size_t>(steps / every_ + 2));
}

void RealtimePace::begin() {
  t0_ = Clock::now();
  const rusage u = self_usage();
  voluntary0_ = u.ru_nvcsw;
  involuntary0_ = u.ru_nivcsw;
}

void RealtimePace::wait_for(std::int64_t k1, const std::function<void()>& check) {
  const auto target = t0_ + std::chrono::duration_cast<Clock::duration>(
                                std::chrono::duration<double>(static_cast<double>(k1) * step_wall_));
  while (Clock::now() < target) {
    check();
    sleep_until(std::min(target, Clock::now() + std::chrono::milliseconds(50)));
  }
  last_lag_ms_ = std::chrono::duration<double, std::milli>(Clock::now() - target).count();
  worst_lag_ms_ = std::max(worst_lag_ms_, last_lag_ms_);
  lags_ms_.push_back(static_cast<float>(last_lag_ms_));
}

double RealtimePace::wall_ms(std::int64_t steps) const {
  return static_cast<double>(steps) * step_wall_ * 1e3;
}

double RealtimePace::lag_quantile(double q) const {
  if (lags_ms_.empty()) return 0;
  auto v = lags_ms_;
  const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(i), v.end());
  return v[i];
}

std::string RealtimePace::summary(std::int64_t playout_now) const {
  const rusage u = self_usage();
  const double wall = std::max(1e-3, std::chrono::duration<double>(Clock::now() - t0_).count());
  return fmt::format(
      ", worst lag {:.3f} ms, last step's lag {:.3f} ms, lag p50 {:.3f} ms, p99 {:.3f} ms over {} "
      "chunks; context switches {:.1f} voluntary, {:.1f} involuntary a second; START reached us "
      "{:.3f} ms after it was sent{}",
      worst_lag_ms_, last_lag_ms_, lag_quantile(0.5), lag_quantile(0.99), lags_ms_.size(),
      static_cast<double>(u.ru_nvcsw - voluntary0_) / wall,
      static_cast<double>(u.ru_nivcsw - involuntary0_) / wall, start_delay_ms_,
      playout_now >= 0 ? fmt::format("; playout delay {:.1f} ms at the end, at most {:.1f} ms",
                                     wall_ms(playout_now), wall_ms(max_playout_))
                       : std::string());
}

CreditWindow::CreditWindow(Dds& dds, const std::string& uav, const std::vector<std::string>& readers,
                           Notifier* notifier, std::int64_t window, std::int64_t steps,
                           Boundary& boundary, Gone gone)
    : uav_(uav), window_(window), steps_(steps), boundary_(boundary), gone_(std::move(gone)) {
  for (const auto& r : readers) taken_[r] = kNotMatched;
  for (const auto& [r, k] : taken_) readers_.emplace_back(r, dds.consumed_reader(uav, r, notifier));
}

bool CreditWindow::allows(std::int64_t last) {
  msg::Consumed c;
  dds::SampleInfo info;
  for (const auto& [r, reader] : readers_)
    while (reader->take_next_sample(&c, &info) == kOk) {
      if (!info.valid_data) continue;
      const std::string topic = consumed_topic(uav_, r);
      const Verdict v = check_consumed(c, r, uav_, steps_);
      if (v || !boundary_.from_writer(topic, info)) {
        if (v) boundary_.reject(topic, info, v);
        continue;
      }
      boundary_.accept(topic, info);
      taken_[r] = std::max(taken_[r], c.step());
    }
  // Nothing before every reader has said hello (its side matched: CreditReporter).
  for (const auto& [r, k] : taken_)
    if (!gone_(r) && (k == kNotMatched || last - k > window_)) return false;
  return true;
}

std::string CreditWindow::lagging(std::int64_t last) const {
  std::string out;
  for (const auto& [r, k] : taken_)
    if (!gone_(r) && (k == kNotMatched || last - k > window_))
      out += (out.empty() ? "" : ", ") + r +
             (k == kNotMatched ? " (not matched)" : " (step " + std::to_string(k) + ")");
  return out;
}

}  // namespace wingman::agents
