#pragma once
// Counts what a test executable allocates: global operator new is replaced and counted (with the
// largest size asked for), and with glibc outside AddressSanitizer so are malloc, calloc and
// realloc, which Eigen and the C library use. A test can also make operator new refuse requests
// above a size (std::bad_alloc, as a machine without the memory would), so that code which
// trusts a corrupt size fails the test without touching gigabytes.
//
// The replacements are definitions (a program replaces operator new once, and never inline):
// include this header in one source file of an executable of its own.
#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <limits>
#include <new>

namespace fisherkit::test_support {

inline std::atomic<long> g_news{0};
inline std::atomic<long> g_mallocs{0};
inline std::atomic<std::size_t> g_largest_new{0};
inline std::atomic<std::size_t> g_new_limit{std::numeric_limits<std::size_t>::max()};

/// True when malloc, calloc and realloc are counted too (glibc, no AddressSanitizer).
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
inline constexpr bool kCountsMalloc = true;
#else
inline constexpr bool kCountsMalloc = false;
#endif

/// The allocations since construction: operator new calls, malloc-family calls (when
/// kCountsMalloc) and the largest operator new request.
class AllocationWatch {
 public:
  AllocationWatch() : news_(g_news.load()), mallocs_(g_mallocs.load()) { g_largest_new = 0; }
  long news() const { return g_news.load() - news_; }
  long mallocs() const { return g_mallocs.load() - mallocs_; }
  std::size_t largest_new() const { return g_largest_new.load(); }

 private:
  long news_, mallocs_;
};

/// While alive, operator new throws std::bad_alloc for requests above `bytes` (without asking
/// malloc for them).
class NewLimit {
 public:
  explicit NewLimit(std::size_t bytes) : previous_(g_new_limit.exchange(bytes)) {}
  ~NewLimit() { g_new_limit = previous_; }
  NewLimit(const NewLimit&) = delete;
  NewLimit& operator=(const NewLimit&) = delete;

 private:
  std::size_t previous_;
};

}  // namespace fisherkit::test_support

void* operator new(std::size_t size) {
  namespace ts = fisherkit::test_support;
  ++ts::g_news;
  for (std::size_t seen = ts::g_largest_new.load();
       size > seen && !ts::g_largest_new.compare_exchange_weak(seen, size);) {
  }
  if (size > ts::g_new_limit.load()) throw std::bad_alloc();
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

// glibc lets a program replace malloc and its siblings (and keeps its own under __libc_*); under
// AddressSanitizer the sanitizer owns them, so only operator new is counted there.
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t size) {
  ++fisherkit::test_support::g_mallocs;
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  ++fisherkit::test_support::g_mallocs;
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  ++fisherkit::test_support::g_mallocs;
  return __libc_realloc(p, size);
}
void free(void* p) {
  __libc_free(p);
}
}
#endif
