#include "wingman/agents/runtime.h"

#include <malloc.h>

#include <atomic>
#include <csignal>

namespace wingman::agents {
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

}  // namespace wingman::agents
