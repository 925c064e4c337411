#include "wingman/transport/notifier.h"

namespace wingman::transport {

void Notifier::notify() {
  {
    std::lock_guard<std::mutex> lock(m_);
    pending_ = true;
  }
  cv_.notify_all();
}

bool Notifier::wait_for(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(m_);
  const bool got = cv_.wait_for(lock, timeout, [this] { return pending_; });
  pending_ = false;
  return got;
}

}  // namespace wingman::transport
