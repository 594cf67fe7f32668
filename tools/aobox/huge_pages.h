// Transparent huge pages for the CLI's allocations (huge_pages.cpp says why).
#pragma once

namespace aobox::cli {

// Runs this executable again with glibc's malloc set to use transparent huge
// pages, unless that is set already or AOBOX_NO_HUGE_PAGES is in the
// environment. Returns only when it did not run it again.
void run_again_with_huge_pages(char** argv);

}  // namespace aobox::cli
