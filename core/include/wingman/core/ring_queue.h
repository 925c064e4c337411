// wingman/core/ring_queue.h: a FIFO with random access that keeps its slots.
//
// Every queue of per-step samples (a follower's leader samples, the monitor's queues, the
// simulator's recent samples with faults) pushes at the back and pops at the front once per
// step. A std::deque<core::Sample> does that with one heap node per element (a Sample is 648
// bytes, more than libstdc++'s 512-byte deque block), so a malloc and a free per step and
// source, plus page faults whenever the heap grows back after a trim: a large share of an
// agent's CPU (docs/performance.md#sample-queues). This queue keeps a power-of-two array of
// slots and reuses them: after warm-up it never allocates.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <utility>
#include <vector>

namespace wingman::core {

/// Elements in insertion order, index 0 the oldest. T must be default-constructible and
/// move-assignable. References stay valid until the element is popped or the queue grows (like
/// std::vector, unlike std::deque: do not hold one across a push).
template <class T>
class RingQueue {
 public:
  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }
  /// Slots held: a push beyond them grows the array.
  std::size_t capacity() const { return slots_.size(); }

  /// The i-th oldest element, i < size() (unchecked, as std::deque's operator[]).
  T& operator[](std::size_t i) { return slots_[(head_ + i) & mask()]; }
  const T& operator[](std::size_t i) const { return slots_[(head_ + i) & mask()]; }
  T& front() { return (*this)[0]; }
  const T& front() const { return (*this)[0]; }
  T& back() { return (*this)[size_ - 1]; }
  const T& back() const { return (*this)[size_ - 1]; }

  /// Appends a value-initialised element (T{} assigned to a reused slot) and returns it.
  T& emplace_back() {
    T& slot = grab();
    slot = T{};
    return slot;
  }
  void push_back(const T& x) {
    if (size_ < slots_.size()) {
      grab() = x;
    } else {  // x may be one of ours, and growing moves them
      T copy = x;
      grab() = std::move(copy);
    }
  }
  void push_back(T&& x) { grab() = std::move(x); }

  /// Removes the oldest element; its slot is kept for reuse. Throws std::logic_error when empty.
  void pop_front() {
    if (size_ == 0) throw std::logic_error("RingQueue::pop_front on an empty queue");
    head_ = (head_ + 1) & mask();
    --size_;
  }
  void clear() { head_ = size_ = 0; }

  /// Room for at least n elements without growing: the slots (the smallest power of two >= n)
  /// are allocated and value-initialised now, so that a queue whose reach is known does not
  /// grow in the middle of a realtime run (growing takes fresh heap, a page fault per 4 KiB, in
  /// every agent at the same moment; docs/performance.md#no-heap-growth-after-start). Elements
  /// are kept; never shrinks.
  void reserve(std::size_t n) {
    if (n <= slots_.size()) return;
    std::size_t c = slots_.empty() ? 8 : slots_.size();
    while (c < n) c *= 2;
    resize_slots(c);
  }

 private:
  std::size_t mask() const { return slots_.size() - 1; }
  /// The slot after the newest element, growing the array (doubling, oldest first) when full.
  T& grab() {
    if (size_ == slots_.size()) resize_slots(slots_.empty() ? 8 : 2 * slots_.size());
    ++size_;
    return back();
  }
  /// Moves the elements, oldest first, into c >= size_ fresh slots (c a power of two).
  void resize_slots(std::size_t c) {
    std::vector<T> bigger(c);
    for (std::size_t i = 0; i < size_; ++i) bigger[i] = std::move((*this)[i]);
    slots_ = std::move(bigger);
    head_ = 0;
  }

  std::vector<T> slots_;  ///< size 0 or a power of two
  std::size_t head_ = 0;  ///< slot of the oldest element
  std::size_t size_ = 0;
};

}  // namespace wingman::core
