#pragma once
// Whether malloc's memory sits on transparent huge pages, and how to ask for it.
//
// Why it matters: between ranks of one host Open MPI copies a large message once,
// the receiver reading the sender's memory (CMA, process_vm_readv), and the kernel
// pins every page of the sender's buffer for each message. A frame's tiles are megabytes of
// memory the link has just filled, never the same twice, so on 4 KiB pages the
// pinning costs the gateway's fan-out about as much as the copy itself; on 2 MiB
// pages it is one page table entry a huge page (bench/RESULTS.md, "Fan-out").
// Linux gives malloc huge pages where THP is `always`, or where it is `madvise`
// and glibc's malloc asks for them (the tunable glibc.malloc.hugetlb=1, glibc ≥ 2.35,
// read from GLIBC_TUNABLES when the process starts: it cannot be set from within).

#include <optional>
#include <string>
#include <string_view>

namespace hrr::memory {

enum class HugePages {
    always,     // the kernel gives every large enough anonymous mapping huge pages
    for_malloc, // THP `madvise`, and malloc asks (glibc.malloc.hugetlb=1 or 2)
    none,       // THP `never`, or `madvise` and malloc does not ask
    unknown,    // no THP setting to read (no such file, or no bracketed mode in it)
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
