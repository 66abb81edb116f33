// Stack painting: runs a function on a thread whose whole stack is a caller-owned buffer filled
// with a pattern, then finds the deepest byte that no longer holds the pattern (the high-water
// mark). The figure is what the code really touched, on the machine (or emulator) it runs on.
//
// glibc puts the thread descriptor and static TLS at the top of a user-supplied stack, so the
// figure of interest is measured from the stack pointer at the thread's entry (entry_frame),
// not from the top of the buffer; both are reported.
// Underestimates only if the deepest written bytes happen to equal the pattern (1 in 2^8 per
// byte, and the scan needs a whole run of them at the boundary to be fooled by more than a few
// bytes).
#pragma once

#include <pthread.h>

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace pampc {
namespace test {

struct StackUse {
  std::size_t from_entry_bytes = 0;  // entry stack pointer - deepest touched byte
  std::size_t total_bytes = 0;       // top of the buffer - deepest touched byte (incl. TLS)
  bool overflowed = false;           // the bottom byte was touched: the buffer was too small
  bool ok = false;                   // the thread ran
};

template <std::size_t kBytes>
class PaintedStack {
 public:
  static constexpr unsigned char kPattern = 0xA5;

  // Runs fn(arg) on a thread on this stack and returns how deep it went.
  StackUse run(void (*fn)(void*), void* arg) {
    std::memset(buffer_, kPattern, kBytes);
    call_ = Call{fn, arg, nullptr};
    StackUse use;
    pthread_attr_t attr;
    if (pthread_attr_init(&attr) != 0) return use;
    pthread_t thread;
    const bool started = pthread_attr_setstack(&attr, buffer_, kBytes) == 0 &&
                         pthread_create(&thread, &attr, &PaintedStack::entry, &call_) == 0;
    pthread_attr_destroy(&attr);
    if (!started || pthread_join(thread, nullptr) != 0) return use;
    std::size_t lowest = 0;  // index of the deepest touched byte (the stack grows down)
    while (lowest < kBytes && buffer_[lowest] == kPattern) ++lowest;
    const std::uintptr_t low_addr = reinterpret_cast<std::uintptr_t>(buffer_ + lowest);
    const std::uintptr_t entry_addr = reinterpret_cast<std::uintptr_t>(call_.entry_frame);
    use.total_bytes = kBytes - lowest;
    use.from_entry_bytes = entry_addr > low_addr ? entry_addr - low_addr : 0;
    use.overflowed = lowest == 0;
    use.ok = true;
    return use;
  }

 private:
  struct Call {
    void (*fn)(void*);
    void* arg;
    void* entry_frame;
  };
  static void* entry(void* p) {
    Call* c = static_cast<Call*>(p);
    c->entry_frame = __builtin_frame_address(0);
    c->fn(c->arg);
    return nullptr;
  }

  alignas(64) unsigned char buffer_[kBytes];
  Call call_{};
};

}  // namespace test
}  // namespace pampc
