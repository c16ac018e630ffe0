// An allocation probe for whole processes, preloaded (LD_PRELOAD) into a
// `hilnet run` and everything it starts: it counts, per thread, every call of
// the malloc family and of mmap, munmap, mremap, brk and sbrk, including a
// direct syscall(SYS_mmap, ...) and its kin, and records when each happened
// (CLOCK_MONOTONIC). At exit each process writes
// $HILNET_ALLOC_PROBE_DIR/alloc_<pid>.json; the test picks the loop threads
// out by their ids (summary.json "threads") and the loop's time window
// (tests/integration/no_allocation_loop_test.cc).
//
// glibc's own allocator calls its internal mmap and brk, which no program can
// interpose; a malloc that grows the heap is counted as the malloc it is.
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#if !defined(__x86_64__)
#error "alloc_probe makes its system calls directly, for x86-64 only"
#endif

namespace {

enum Kind : uint8_t { kMalloc, kCalloc, kRealloc, kMemalign, kMmap, kMunmap, kMremap, kBrk, kKinds };
constexpr const char* kKindNames[kKinds] = {"malloc", "calloc", "realloc", "memalign", "mmap", "munmap", "mremap", "brk"};

// Fixed tables: the probe itself never allocates. A thread's events are
// counted in 1 ms bins of CLOCK_MONOTONIC, one entry per bin that saw any
// (a loop that allocates every sample fills one entry per millisecond; the
// start-up, thousands of allocations, a few dozen), up to kBinsPerThread.
constexpr int kThreads = 128;
constexpr int kBinsPerThread = 8192;
constexpr int64_t kBinNs = 1'000'000;

struct Bin {
  int64_t ms;         // CLOCK_MONOTONIC / 1 ms
  uint32_t events;
  uint32_t kinds;     // a bit per Kind seen
};

struct ThreadRecord {
  std::atomic<int> tid{0};
  uint32_t events = 0;  // all of them, binned or not (only this thread writes)
  uint32_t bins = 0;
  int64_t last_ns = 0;
  Bin binned[kBinsPerThread]{};
};

// constinit: zero before any code runs. Initialised at load time instead, the
// table would be wiped after other libraries' constructors had allocated.
constinit ThreadRecord g_threads[kThreads];
constinit std::atomic<uint32_t> g_lost_threads{0};  // threads beyond the table

__attribute__((tls_model("initial-exec"))) thread_local ThreadRecord* t_record = nullptr;
__attribute__((tls_model("initial-exec"))) thread_local bool t_inside = false;  // the probe's own calls

// The system calls themselves, made directly (x86-64): resolving libc's
// through dlsym can fail, or allocate, while the loader is still starting the
// process, and the probe must work from the first call of all.
long raw_syscall(long nr, long a = 0, long b = 0, long c = 0, long d = 0, long e = 0, long f = 0) {
  long ret;
  register long r10 __asm__("r10") = d;
  register long r8 __asm__("r8") = e;
  register long r9 __asm__("r9") = f;
  __asm__ volatile("syscall" : "=a"(ret) : "a"(nr), "D"(a), "S"(b), "d"(c), "r"(r10), "r"(r8), "r"(r9) : "rcx", "r11", "memory");
  return ret;
}

// The kernel's -errno as libc returns it: -1 and errno.
long as_libc(long ret) {
  if (ret < 0 && ret > -4096) {
    errno = static_cast<int>(-ret);
    return -1;
  }
  return ret;
}

int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

ThreadRecord* record_of_this_thread() {
  if (t_record != nullptr) return t_record;
  const int tid = static_cast<int>(gettid());
  for (int i = 0, slot = tid % kThreads; i < kThreads; ++i, slot = (slot + 1) % kThreads) {
    int expected = 0;
    if (g_threads[slot].tid.compare_exchange_strong(expected, tid) || expected == tid) {
      t_record = &g_threads[slot];
      return t_record;
    }
  }
  g_lost_threads.fetch_add(1, std::memory_order_relaxed);
  return nullptr;
}

void note(Kind kind) {
  if (t_inside) return;
  t_inside = true;
  if (ThreadRecord* r = record_of_this_thread()) {
    const int64_t t = now_ns(), ms = t / kBinNs;
    ++r->events;
    r->last_ns = t;
    if (r->bins > 0 && r->binned[r->bins - 1].ms == ms) {
      ++r->binned[r->bins - 1].events;
      r->binned[r->bins - 1].kinds |= 1u << kind;
    } else if (r->bins < kBinsPerThread) {
      r->binned[r->bins++] = Bin{ms, 1, 1u << kind};
    }
  }
  t_inside = false;
}

// At exit: one JSON file, written with the stack and write(2) only.
void write_report() {
  const char* dir = std::getenv("HILNET_ALLOC_PROBE_DIR");
  if (dir == nullptr) return;
  t_inside = true;
  char path[4096];
  std::snprintf(path, sizeof path, "%s/alloc_%d.json", dir, static_cast<int>(getpid()));
  const int fd = ::open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return;
  char line[256];
  auto put = [&](const char* text, int n) { (void)!::write(fd, text, static_cast<size_t>(n)); };
  put(line, std::snprintf(line, sizeof line, "{\"pid\": %d, \"bin_ns\": %lld, \"bins_per_thread\": %d, \"lost_threads\": %u, \"kinds\": [",
                          static_cast<int>(getpid()), static_cast<long long>(kBinNs), kBinsPerThread, g_lost_threads.load()));
  for (int k = 0; k < kKinds; ++k) put(line, std::snprintf(line, sizeof line, "%s\"%s\"", k ? ", " : "", kKindNames[k]));
  put("], \"threads\": [", 15);
  bool first = true;
  for (const ThreadRecord& r : g_threads) {
    const int tid = r.tid.load();
    if (tid == 0) continue;
    put(line, std::snprintf(line, sizeof line, "%s\n{\"tid\": %d, \"events\": %u, \"last_ns\": %lld, \"bins_full\": %s, \"bins\": [",
                            first ? "" : ",", tid, r.events, static_cast<long long>(r.last_ns), r.bins == kBinsPerThread ? "true" : "false"));
    first = false;
    for (uint32_t i = 0; i < r.bins; ++i) {
      put(line, std::snprintf(line, sizeof line, "%s[%lld, %u, %u]", i ? ", " : "", static_cast<long long>(r.binned[i].ms),
                              r.binned[i].events, r.binned[i].kinds));
    }
    put("]}", 2);
  }
  put("\n]}\n", 4);
  ::close(fd);
}

__attribute__((constructor)) void start() { std::atexit(write_report); }

}  // namespace

extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void __libc_free(void*);

__attribute__((visibility("default"))) void* malloc(size_t n) {
  note(kMalloc);
  return __libc_malloc(n);
}
__attribute__((visibility("default"))) void* calloc(size_t count, size_t n) {
  note(kCalloc);
  return __libc_calloc(count, n);
}
__attribute__((visibility("default"))) void* realloc(void* p, size_t n) {
  note(kRealloc);
  return __libc_realloc(p, n);
}
__attribute__((visibility("default"))) void* aligned_alloc(size_t alignment, size_t n) {
  note(kMemalign);
  return __libc_memalign(alignment, n);
}
__attribute__((visibility("default"))) void* memalign(size_t alignment, size_t n) {
  note(kMemalign);
  return __libc_memalign(alignment, n);
}
__attribute__((visibility("default"))) int posix_memalign(void** out, size_t alignment, size_t n) {
  note(kMemalign);
  *out = __libc_memalign(alignment, n);
  return *out != nullptr ? 0 : ENOMEM;
}
__attribute__((visibility("default"))) void free(void* p) { __libc_free(p); }

__attribute__((visibility("default"))) void* mmap(void* addr, size_t length, int prot, int flags, int fd, off_t offset) {
  note(kMmap);
  return reinterpret_cast<void*>(as_libc(raw_syscall(SYS_mmap, reinterpret_cast<long>(addr), static_cast<long>(length), prot, flags, fd, offset)));
}
__attribute__((visibility("default"))) int munmap(void* addr, size_t length) {
  note(kMunmap);
  return static_cast<int>(as_libc(raw_syscall(SYS_munmap, reinterpret_cast<long>(addr), static_cast<long>(length))));
}
__attribute__((visibility("default"))) void* mremap(void* old, size_t old_size, size_t new_size, int flags, ...) {
  note(kMremap);
  va_list ap;
  va_start(ap, flags);
  void* new_address = va_arg(ap, void*);
  va_end(ap);
  return reinterpret_cast<void*>(as_libc(raw_syscall(SYS_mremap, reinterpret_cast<long>(old), static_cast<long>(old_size),
                                                     static_cast<long>(new_size), flags, reinterpret_cast<long>(new_address))));
}
void* __sbrk(intptr_t);
__attribute__((visibility("default"))) int brk(void* addr) {
  note(kBrk);
  // The kernel answers with the break it set; it refused when that is short.
  const long now = raw_syscall(SYS_brk, reinterpret_cast<long>(addr));
  if (now < reinterpret_cast<long>(addr)) {
    errno = ENOMEM;
    return -1;
  }
  return 0;
}
__attribute__((visibility("default"))) void* sbrk(intptr_t increment) {
  note(kBrk);
  return __sbrk(increment);
}
// A direct system call through libc's syscall(): the memory ones are counted.
__attribute__((visibility("default"))) long syscall(long number, ...) {
  va_list ap;
  va_start(ap, number);
  long a[6];
  for (long& x : a) x = va_arg(ap, long);
  va_end(ap);
  switch (number) {
    case SYS_mmap: note(kMmap); break;
    case SYS_munmap: note(kMunmap); break;
    case SYS_mremap: note(kMremap); break;
    case SYS_brk: note(kBrk); break;
    default: break;
  }
  return as_libc(raw_syscall(number, a[0], a[1], a[2], a[3], a[4], a[5]));
}
}
