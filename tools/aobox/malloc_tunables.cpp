#include "malloc_tunables.h"

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace aobox::cli {

namespace {

// A bake touches gigabytes of fresh memory, and on the development VM the
// kernel's zeroing of each new page was a large part of a 1.7 M-vertex bake
// (docs/performance.md). Two things cut it:
// - hugetlb=1: malloc asks for transparent huge pages, one fault per 2 MB
//   instead of per 4 KB (the fixed costs fell from 3.6 to 2.1 s);
// - by default glibc gives each block above a dynamic threshold its own
//   mapping and unmaps it when freed, and trims the heap's top, so every
//   large temporary array of every phase is faulted in and zeroed again.
//   The largest threshold glibc accepts (32 MB) sends all but the largest
//   arrays to the heap, the trim threshold keeps freed memory for the next
//   phase, and the top pad grows the heap in large steps. With these,
//   system time fell from 2.5 to 0.7 s and the whole process from 11.7 to
//   9.1 s (cache, 1.7 M vertices); peak memory rose 7%.
// Tunables are read only when a process starts, hence the restart.
constexpr const char* kTunables[] = {
    "glibc.malloc.hugetlb=1",
    "glibc.malloc.mmap_threshold=33554432",
    "glibc.malloc.trim_threshold=68719476736",
    "glibc.malloc.top_pad=268435456",
};

}  // namespace

void run_again_with_malloc_tunables(char** argv) {
  if (std::getenv("AOBOX_NO_MALLOC_TUNABLES")) return;
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  std::string value = tunables ? tunables : "";
  bool added = false;
  for (const char* tunable : kTunables) {
    std::string name(tunable, std::strchr(tunable, '='));
    if (value.find(name + "=") != std::string::npos) continue;  // set already: by us, or by the user
    value += (value.empty() ? "" : ":") + std::string(tunable);
    added = true;
  }
  if (!added || setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Still here: exec failed (no /proc?). Carry on with glibc's defaults.
  if (tunables)
    setenv("GLIBC_TUNABLES", tunables, 1);
  else
    unsetenv("GLIBC_TUNABLES");
}

}  // namespace aobox::cli
