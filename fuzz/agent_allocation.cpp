// Linked into the agent fuzz targets only. ASan's operator new reports an allocation it cannot
// serve as a fatal error instead of throwing std::bad_alloc as the real one does, so a valid
// configuration larger than the fuzz runs let a process allocate (ASAN_OPTIONS
// allocator_may_return_null=1:max_allocation_size_mb=256, fuzz/CMakeLists.txt) could not be told
// apart from a memory error. These replacements serve new and delete from malloc and free (still
// checked by ASan) and throw std::bad_alloc when malloc returns null, as the real operator new
// does.
#include <cstdlib>
#include <new>

namespace {

void* allocate(std::size_t size) {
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
