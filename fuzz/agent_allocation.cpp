// Linked into the agent fuzz targets only. ASan's operator new reports an allocation it cannot
// serve as a fatal error instead of throwing std::bad_alloc as the real one does, so a reader
// that asks for gigabytes on the word of a corrupt file (known issue D, fuzz/README.md) could not
// be told apart from a memory error. These replacements serve new and delete from malloc and
// free (still checked by ASan) and, in a tolerant run (tolerance.hpp), throw std::bad_alloc above
// kTolerantLimit like an allocation that fails.
#include "tolerance.hpp"

#include <cstdlib>
#include <new>

namespace {

constexpr std::size_t kTolerantLimit = std::size_t{256} << 20;

void* allocate(std::size_t size) {
  if (fisherkit::fuzz::tolerant() && size > kTolerantLimit) throw std::bad_alloc();
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}

}  // namespace

void* operator new(std::size_t size) {
  return allocate(size);
}
void* operator new[](std::size_t size) {
  return allocate(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return allocate(size);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return allocate(size);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
