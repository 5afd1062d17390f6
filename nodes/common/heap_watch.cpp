#include "nodes/common/heap_watch.hpp"

#include <execinfo.h>
#include <link.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstring>
#include <algorithm>
#include <cstdint>

// glibc's own allocator entry points: the wrappers below forward to them.
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
}

namespace {

// initial-exec TLS: reading it never allocates (the executable's own static TLS block).
__attribute__((tls_model("initial-exec"))) thread_local bool t_watching = false;
__attribute__((tls_model("initial-exec"))) thread_local bool t_in_hook = false;

std::atomic<uint64_t> g_allocations{0};
std::atomic<uint64_t> g_dds_allocations{0};
// Where Cyclone DDS is mapped: allocations it makes itself are counted apart. That is libddsc,
// and in secure mode its security plugins and the OpenSSL library they encrypt with (they
// allocate per message sent: thousands a second).
constexpr int kMaxDdsRanges = 8;
std::atomic<uintptr_t> g_dds_lo[kMaxDdsRanges]{}, g_dds_hi[kMaxDdsRanges]{};
std::atomic<int> g_dds_ranges{0};
std::atomic<bool> g_dds_mapped{false};
std::atomic<uint64_t> g_threads{0};
std::atomic<bool> g_stack_taken{false};
void* g_stack[32];
int g_stack_depth = 0;

inline void note(const void* caller) noexcept {
  if (!t_watching || t_in_hook) return;
  const auto at = reinterpret_cast<uintptr_t>(caller);
  const int ranges = g_dds_ranges.load(std::memory_order_relaxed);
  for (int i = 0; i < ranges; ++i) {
    if (at >= g_dds_lo[i].load(std::memory_order_relaxed) && at < g_dds_hi[i].load(std::memory_order_relaxed)) {
      g_dds_allocations.fetch_add(1, std::memory_order_relaxed);
      return;
    }
  }
  t_in_hook = true;  // backtrace() may allocate on its first call: do not count or recurse
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (!g_stack_taken.exchange(true)) g_stack_depth = backtrace(g_stack, 32);
  t_in_hook = false;
}

}  // namespace

extern "C" {

void* malloc(std::size_t size) {
  note(__builtin_return_address(0));
  return __libc_malloc(size);
}

void* calloc(std::size_t n, std::size_t size) {
  note(__builtin_return_address(0));
  return __libc_calloc(n, size);
}

void* realloc(void* p, std::size_t size) {
  note(__builtin_return_address(0));
  return __libc_realloc(p, size);
}

void* memalign(std::size_t alignment, std::size_t size) {
  note(__builtin_return_address(0));
  return __libc_memalign(alignment, size);
}

void* aligned_alloc(std::size_t alignment, std::size_t size) {
  note(__builtin_return_address(0));
  return __libc_memalign(alignment, size);
}

int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return EINVAL;
  note(__builtin_return_address(0));
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr && size != 0) return ENOMEM;
  *out = p;
  return 0;
}

}  // extern "C"

namespace hil::node::heap {

void watch_this_thread() noexcept {
  if (!g_dds_mapped.exchange(true)) {
    // Once, at the first watch: by then the participants exist, so the plugins are loaded.
    dl_iterate_phdr(
        [](dl_phdr_info* info, std::size_t, void*) -> int {
          if (info->dlpi_name == nullptr) return 0;
          const char* n = info->dlpi_name;
          if (std::strstr(n, "libddsc") == nullptr && std::strstr(n, "libdds_security_") == nullptr &&
              std::strstr(n, "libcrypto.so") == nullptr && std::strstr(n, "libssl.so") == nullptr) {
            return 0;
          }
          uintptr_t lo = UINTPTR_MAX, hi = 0;
          for (int i = 0; i < info->dlpi_phnum; ++i) {
            const auto& ph = info->dlpi_phdr[i];
            if (ph.p_type != PT_LOAD || (ph.p_flags & PF_X) == 0) continue;
            lo = std::min<uintptr_t>(lo, info->dlpi_addr + ph.p_vaddr);
            hi = std::max<uintptr_t>(hi, info->dlpi_addr + ph.p_vaddr + ph.p_memsz);
          }
          const int k = g_dds_ranges.load();
          if (hi == 0 || k >= kMaxDdsRanges) return 0;
          g_dds_lo[k] = lo;
          g_dds_hi[k] = hi;
          g_dds_ranges = k + 1;
          return 0;
        },
        nullptr);
  }
  if (!t_watching) g_threads.fetch_add(1, std::memory_order_relaxed);
  t_watching = true;
}

void unwatch_this_thread() noexcept { t_watching = false; }

Pause::Pause() noexcept : was_watching_(t_watching) { t_watching = false; }
Pause::~Pause() { t_watching = was_watching_; }

uint64_t allocations() noexcept { return g_allocations.load(std::memory_order_relaxed); }

uint64_t dds_allocations() noexcept { return g_dds_allocations.load(std::memory_order_relaxed); }

uint64_t watched_threads() noexcept { return g_threads.load(std::memory_order_relaxed); }

void print_first_allocation_stack() noexcept {
  if (!g_stack_taken.load() || g_stack_depth <= 0) return;
  static const char kHead[] = "first heap allocation in a loop, call stack (addr2line -e EXE resolves it):\n";
  (void)!write(STDERR_FILENO, kHead, sizeof kHead - 1);
  backtrace_symbols_fd(g_stack, g_stack_depth, STDERR_FILENO);
}

}  // namespace hil::node::heap
