#pragma once
// Whether malloc asks for transparent huge pages, and how to have it ask.
//
// Why it matters: between ranks of one host Open MPI copies a large message once,
// the receiver reading the sender's memory (CMA, process_vm_readv), and the kernel
// pins every page of the sender's buffer for each message. A frame's tiles are
// megabytes of memory the link has just filled, never the same twice, so on 4 KiB
// pages the pinning costs the gateway's fan-out into a node of its own host a fifth
// to a third of its throughput (bench/RESULTS.md, "Fan-out").
// Linux gives malloc's memory transparent huge pages where THP is `always`, or
// where it is `madvise` and glibc's malloc asks for them (the tunable
// glibc.malloc.hugetlb=1, glibc ≥ 2.35, read from GLIBC_TUNABLES when the process
// starts: it cannot be set from within). Whether a given buffer then sits on a huge
// page is the kernel's to decide (defragmentation, free memory): this says what
// was asked, not what was granted.

#include <optional>
#include <string>
#include <string_view>

namespace hrr::memory {

enum class HugePages {
    always,      // THP `always`: the kernel gives large enough anonymous mappings huge pages unasked
    for_malloc,  // THP `madvise`, and malloc asks (glibc.malloc.hugetlb=1)
    none,        // THP `never`, or `madvise` and malloc does not ask
    reserved,    // glibc.malloc.hugetlb=2 or a page size: malloc maps the reserved HugeTLB pool
                 // (/proc/sys/vm/nr_hugepages), 4 KiB pages where that is empty
    unknown,     // no THP setting to read (no such file, or no bracketed mode in it)
};

// `thp_enabled`: the text of /sys/kernel/mm/transparent_hugepage/enabled ("always [madvise] never");
// `tunables`: GLIBC_TUNABLES, nullopt where unset.
HugePages malloc_huge_pages(std::string_view thp_enabled, std::optional<std::string_view> tunables);
// This process's, from the kernel's setting and its own environment.
HugePages malloc_huge_pages();
const char* to_string(HugePages h);

// GLIBC_TUNABLES for a child that is to have malloc ask for huge pages: `tunables`
// with glibc.malloc.hugetlb=1 added, unless it already says what it wants of it.
std::string tunables_with_huge_pages(std::optional<std::string_view> tunables);

}  // namespace hrr::memory
