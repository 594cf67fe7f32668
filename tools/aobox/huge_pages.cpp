#include "huge_pages.h"

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace aobox::cli {

// glibc's malloc asks the kernel for transparent huge pages only when the
// tunable glibc.malloc.hugetlb=1 is set, and tunables are read when a
// process starts, so the CLI sets it and runs itself again, once. A bake
// touches gigabytes of fresh memory: on the development VM each first touch
// of a 4 KB page cost so much that huge pages made a 1.7 M-vertex bake 20%
// faster, Monte Carlo and cache alike (docs/performance.md). Without
// transparent huge pages in the kernel the tunable does nothing.
void run_again_with_huge_pages(char** argv) {
  if (std::getenv("AOBOX_NO_HUGE_PAGES")) return;
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (tunables && std::strstr(tunables, "glibc.malloc.hugetlb")) return;  // set already: by us, or by the user
  std::string value = "glibc.malloc.hugetlb=1";
  if (tunables && *tunables) value = std::string(tunables) + ":" + value;
  if (setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Still here: exec failed (no /proc?). Carry on with normal pages.
  if (tunables)
    setenv("GLIBC_TUNABLES", tunables, 1);
  else
    unsetenv("GLIBC_TUNABLES");
}

}  // namespace aobox::cli
