#include "tests/support/allocation_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

// GCC says a sanitizer is on by __SANITIZE_*__, clang by __has_feature (clang 14 defines neither
// macro): with either, the sanitizer owns malloc and only operator new is counted.
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define PAMPC_SANITIZER_OWNS_MALLOC 1
#endif
#endif
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__) && \
    !defined(PAMPC_SANITIZER_OWNS_MALLOC)
#define PAMPC_COUNT_MALLOC 1
#else
#define PAMPC_COUNT_MALLOC 0
#endif

namespace {
std::atomic<std::size_t> g_allocations{0};
// operator new is counted here only when malloc is not (else it would count twice).
inline void countNew() {
  if (!PAMPC_COUNT_MALLOC) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}

namespace pampc {
namespace test {
std::size_t totalAllocations() { return g_allocations.load(std::memory_order_relaxed); }
}  // namespace test
}  // namespace pampc

// ---- operator new / delete (every form funnels through these) ----
void* operator new(std::size_t size) {
  countNew();
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return ::operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  countNew();
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t& t) noexcept {
  return ::operator new(size, t);
}
void* operator new(std::size_t size, std::align_val_t al) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);  // posix_memalign is not wrapped
  void* p = nullptr;
  const std::size_t a = static_cast<std::size_t>(al) < sizeof(void*) ? sizeof(void*)
                                                                       : static_cast<std::size_t>(al);
  if (posix_memalign(&p, a, size == 0 ? 1 : size) != 0) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t size, std::align_val_t al) { return ::operator new(size, al); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

// ---- malloc family on glibc (not under sanitizers, which own malloc) ----
#if PAMPC_COUNT_MALLOC
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, size);
}
}
namespace pampc {
namespace test {
bool countsMalloc() { return true; }
}  // namespace test
}  // namespace pampc
#else
namespace pampc {
namespace test {
bool countsMalloc() { return false; }
}  // namespace test
}  // namespace pampc
#endif
