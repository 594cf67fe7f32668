// glibc malloc tunables for the CLI's allocations (malloc_tunables.cpp says why).
#pragma once

namespace aobox::cli {

// Runs this executable again, once, with glibc's malloc set to use
// transparent huge pages and to keep the memory it frees, unless
// GLIBC_TUNABLES names each of those tunables already or
// AOBOX_NO_MALLOC_TUNABLES is in the environment. Returns only when it did
// not run it again.
void run_again_with_malloc_tunables(char** argv);

}  // namespace aobox::cli
