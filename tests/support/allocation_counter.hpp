#pragma once

// Allocation counting for the "no allocation in a step" tests. Include this header in
// exactly one file of a test executable: it replaces the allocation functions. Without
// AddressSanitizer the executable interposes malloc/calloc/realloc (glibc's __libc_*
// do the work), which sees operator new and Eigen's heap buffers alike; under ASan, whose
// runtime owns malloc, it replaces the global operator new instead (Eigen's own
// aligned_malloc is then not seen).
namespace {
bool countAllocations = false;
long allocationCount = 0;
}  // namespace

#if defined(__SANITIZE_ADDRESS__)
#include <cstdlib>
#include <new>
// The replacement operator new takes its memory from malloc, so the replacement delete's
// free() matches it; GCC 12 cannot see that through the replacement (-Wmismatched-new-delete).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t size)
{
    if (countAllocations) ++allocationCount;
    if (void* p = std::malloc(size ? size : 1)) return p;
    throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#else
#include <cstddef>
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* malloc(std::size_t size) noexcept
{
    if (countAllocations) ++allocationCount;
    return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept
{
    if (countAllocations) ++allocationCount;
    return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) noexcept
{
    if (countAllocations) ++allocationCount;
    return __libc_realloc(p, size);
}
}
#endif

namespace {

/// Allocations made by `f`.
template <class F>
long allocationsIn(F&& f)
{
    allocationCount = 0;
    countAllocations = true;
    f();
    countAllocations = false;
    return allocationCount;
}

}  // namespace
