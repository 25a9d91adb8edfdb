// Single-core hand-over between the main loop and the ISR, without locks or <atomic> (not in the
// freestanding header list; the GCC __atomic builtins give the ordering). The ISR preempts the main loop
// and runs to completion, which both schemes rely on:
//  - DoubleBuffer<X>: the main loop writes the next value, the ISR swaps it in at its next period boundary
//    (moteus next_data_/current_data_). write() first withdraws any pending value, so the ISR can never swap
//    a half-written buffer.
//  - Published<X>: the ISR publishes a value; the main loop copies it and retries if an ISR ran meanwhile
//    (sequence counter).
// Neither is safe for two threads on two cores; the SIL runs the ISR and the main loop on one thread.
// The ISR's side orders its accesses for the compiler only (relaxed loads and stores between signal
// fences): on one core an interrupted main loop observes its own and the ISR's accesses in program order
// and cannot run again before the ISR returns, so no barrier instruction (DMB) is needed there.
#pragma once

#include <cstdint>
#include <utility>

namespace focrt::fw {

template <class X>
class DoubleBuffer {
 public:
  // Main loop.
  void write(const X& x) {
    __atomic_store_n(&pending_, false, __ATOMIC_SEQ_CST);  // the ISR will not swap from here on
    *next_ = x;
    __atomic_store_n(&pending_, true, __ATOMIC_RELEASE);
  }
  bool pending() const { return __atomic_load_n(&pending_, __ATOMIC_ACQUIRE); }

  // RT: swap in a pending value; true if one arrived this period.
  bool isr_swap() {
    if (!__atomic_load_n(&pending_, __ATOMIC_RELAXED)) return false;
    __atomic_signal_fence(__ATOMIC_SEQ_CST);
    std::swap(current_, next_);
    __atomic_signal_fence(__ATOMIC_SEQ_CST);
    __atomic_store_n(&pending_, false, __ATOMIC_RELAXED);
    return true;
  }
  // RT: the value in use.
  const X& isr_current() const { return *current_; }

 private:
  X a_{};
  X b_{};
  X* current_ = &a_;
  X* next_ = &b_;
  bool pending_ = false;
};

template <class X>
class Published {
 public:
  // RT: fill the value in place between isr_begin() and isr_end() (no copy in the ISR).
  X& isr_begin() {
    __atomic_store_n(&seq_, seq_ + 1, __ATOMIC_RELAXED);
    __atomic_signal_fence(__ATOMIC_SEQ_CST);
    return value_;
  }
  void isr_end() {
    __atomic_signal_fence(__ATOMIC_SEQ_CST);
    __atomic_store_n(&seq_, seq_ + 1, __ATOMIC_RELAXED);
  }
  // RT: the value itself, for an ISR that keeps its state in it (update only between begin and end).
  X& isr_value() { return value_; }
  // RT: publish a whole value.
  void isr_publish(const X& x) {
    isr_begin() = x;
    isr_end();
  }

  // Main loop: a consistent copy.
  X read() const {
    X out;
    std::uint32_t s0 = 0;
    std::uint32_t s1 = 0;
    do {
      s0 = __atomic_load_n(&seq_, __ATOMIC_ACQUIRE);
      __atomic_signal_fence(__ATOMIC_SEQ_CST);
      out = value_;
      __atomic_signal_fence(__ATOMIC_SEQ_CST);
      s1 = __atomic_load_n(&seq_, __ATOMIC_ACQUIRE);
    } while (s0 != s1 || (s0 & 1U) != 0);
    return out;
  }

 private:
  X value_{};
  std::uint32_t seq_ = 0;
};

}  // namespace focrt::fw
