// Heap-call counting for the "no allocation after setup" tests.
//
// Include this header in exactly ONE translation unit of a test executable: it defines the C
// allocation entry points (malloc, calloc, realloc, aligned_alloc, memalign, posix_memalign),
// which forward to glibc's __libc_* functions and count a call while the calling thread has
// counting switched on. Everything that reaches the heap — operator new, Eigen's aligned
// malloc, std containers — goes through them. Counting is per thread, so a worker thread
// (e.g. the landing controller's solver) may allocate freely while the tick thread is checked.
//
// Under AddressSanitizer the interposition is off (its allocator owns these symbols):
// LANDKIT_COUNT_MALLOC is 0 and tests are expected to GTEST_SKIP; they run in the Release suite.
#pragma once

#include <atomic>
#include <cstddef>

#if defined(__SANITIZE_ADDRESS__)
#define LANDKIT_COUNT_MALLOC 0
#else
#define LANDKIT_COUNT_MALLOC 1
#endif

namespace landkit::test {

inline std::atomic<long> g_heap_calls{0};
inline thread_local bool t_counting = false;

inline void NoteHeapCall() {
  if (t_counting) g_heap_calls.fetch_add(1, std::memory_order_relaxed);
}

// Counts this thread's heap calls while alive (starting from zero).
class HeapCallCounter {
 public:
  HeapCallCounter() {
    g_heap_calls.store(0);
    t_counting = true;
  }
  ~HeapCallCounter() { t_counting = false; }
  HeapCallCounter(const HeapCallCounter&) = delete;
  HeapCallCounter& operator=(const HeapCallCounter&) = delete;
  long count() const { return g_heap_calls.load(); }
};

// Whether the counting sees an allocation at all (a heap allocation made while counting), so
// that a "no allocation" test can show it could fail.
inline bool CounterSeesAllocations() {
  long seen = 0;
  {
    HeapCallCounter counter;
    // Through a volatile pointer, so that the compiler cannot drop the new / delete pair.
    static std::atomic<long>* volatile probe = nullptr;
    probe = new std::atomic<long>(1);
    seen = counter.count();
    delete probe;
    probe = nullptr;
  }
  return seen > 0;
}

}  // namespace landkit::test

#if LANDKIT_COUNT_MALLOC
extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t count, size_t size);
void* __libc_realloc(void* ptr, size_t size);
void* __libc_memalign(size_t alignment, size_t size);

void* malloc(size_t size) {
  landkit::test::NoteHeapCall();
  return __libc_malloc(size);
}
void* calloc(size_t count, size_t size) {
  landkit::test::NoteHeapCall();
  return __libc_calloc(count, size);
}
void* realloc(void* ptr, size_t size) {
  landkit::test::NoteHeapCall();
  return __libc_realloc(ptr, size);
}
void* aligned_alloc(size_t alignment, size_t size) {
  landkit::test::NoteHeapCall();
  return __libc_memalign(alignment, size);
}
void* memalign(size_t alignment, size_t size) {
  landkit::test::NoteHeapCall();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, size_t alignment, size_t size) {
  landkit::test::NoteHeapCall();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}  // extern "C"
#endif
