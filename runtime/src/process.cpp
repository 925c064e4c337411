#include "wingman/runtime/process.h"

#include <malloc.h>
#include <spdlog/cfg/env.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>

#include "wingman/util/process.h"

namespace wingman::runtime {
namespace {
std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the stop flag is set in a signal handler");
void on_signal(int) { g_stop.store(true); }
}  // namespace

void request_stop() noexcept { g_stop.store(true); }
bool stop_requested() noexcept { return g_stop.load(); }
void stop_on_signals() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

void tune_malloc() {
  // Both set explicitly: setting either turns malloc's dynamic adjustment of both off.
  ::mallopt(M_MMAP_THRESHOLD, 32 << 20);  // [bytes] only blocks of 32 MiB or more are mmap'd
  ::mallopt(M_TRIM_THRESHOLD, 256 << 20); // [bytes] the heap's top is trimmed beyond 256 MiB
  ::mallopt(M_ARENA_MAX, 1);              // every thread allocates from the main heap
}

int parse_rt_priority(const std::string& v) {
  if (v == "auto") return -1;
  if (v == "off") return 0;
  std::size_t end = 0;
  int p = 0;
  try {
    p = std::stoi(v, &end);
  } catch (const std::exception&) {
    end = 0;
  }
  if (end == 0 || end != v.size() || p < 1 || p > 99)
    throw std::invalid_argument("expected auto, off or a SCHED_RR priority 1..99, not '" + v + "'");
  return p;
}

Scheduling apply_rt_priority(int rt_priority, bool realtime) {
  if (rt_priority == 0) return {"normal (--rt-priority off)", {}};
  if (rt_priority < 0 && !realtime) return {"normal (lockstep: --rt-priority N for SCHED_RR)", {}};
  const int p = rt_priority < 0 ? kDefaultRtPriority : rt_priority;
  const std::string refused = util::set_round_robin(p);
  if (refused.empty()) return {"SCHED_RR priority " + std::to_string(p), {}};
  const std::string why = "SCHED_RR priority " + std::to_string(p) + " refused: " + refused +
                          " (it takes root, CAP_SYS_NICE or `ulimit -r " + std::to_string(p) + "`)";
  if (rt_priority > 0) throw std::invalid_argument("--rt-priority " + std::to_string(p) + ": " + why);
  return {"normal (" + why + ")", why};
}

void setup_logging(const std::string& name, const std::string& level) {
  auto logger = spdlog::stderr_color_mt(name.empty() ? "wingman" : name);
  logger->set_pattern("[%H:%M:%S.%e] [%n] [%l] %v");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::info);
  spdlog::cfg::load_env_levels();
  if (!level.empty()) spdlog::set_level(spdlog::level::from_str(level));
}

}  // namespace wingman::runtime
