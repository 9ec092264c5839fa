// Whether malloc asks for huge pages (common/memory/huge_pages.hpp): the kernel's THP mode and glibc's
// tunable read as the kernel and glibc 2.36 read them.
#include <gtest/gtest.h>

#include "common/memory/huge_pages.hpp"

using namespace hrr::memory;

TEST(HugePages, TheKernelsBracketedModeDecidesAndMadviseNeedsMallocToAsk) {
    EXPECT_EQ(malloc_huge_pages("[always] madvise never\n", std::nullopt), HugePages::always);
    EXPECT_EQ(malloc_huge_pages("always madvise [never]\n", "glibc.malloc.hugetlb=1"), HugePages::none);
    EXPECT_EQ(malloc_huge_pages("always [madvise] never\n", std::nullopt), HugePages::none);
    EXPECT_EQ(malloc_huge_pages("always [madvise] never\n", "glibc.malloc.hugetlb=1"), HugePages::for_malloc);
    EXPECT_EQ(malloc_huge_pages("always [madvise] never\n", "glibc.malloc.hugetlb=0"), HugePages::none);
    EXPECT_EQ(malloc_huge_pages("always [madvise] never\n", "glibc.malloc.arena_max=2:glibc.malloc.hugetlb=1"), HugePages::for_malloc);
    // glibc takes the last of a repeated tunable; a name that only begins alike is another tunable.
    EXPECT_EQ(malloc_huge_pages("always [madvise] never", "glibc.malloc.hugetlb=1:glibc.malloc.hugetlb=0"), HugePages::none);
    EXPECT_EQ(malloc_huge_pages("always [madvise] never", "xglibc.malloc.hugetlb=1"), HugePages::none);
    // Numbers as strtoul reads them, trailing characters ignored.
    EXPECT_EQ(malloc_huge_pages("always [madvise] never", "glibc.malloc.hugetlb=0x1"), HugePages::for_malloc);
    EXPECT_EQ(malloc_huge_pages("always [madvise] never", "glibc.malloc.hugetlb=1x"), HugePages::for_malloc);
    EXPECT_EQ(malloc_huge_pages("always [madvise] never", "glibc.malloc.hugetlb="), HugePages::none);
}

TEST(HugePages, TwoOrAPageSizeIsTheReservedPoolWhateverTHPSays) {
    EXPECT_EQ(malloc_huge_pages("always [madvise] never", "glibc.malloc.hugetlb=2"), HugePages::reserved);
    EXPECT_EQ(malloc_huge_pages("always madvise [never]", "glibc.malloc.hugetlb=2"), HugePages::reserved);
    EXPECT_EQ(malloc_huge_pages("", "glibc.malloc.hugetlb=2097152"), HugePages::reserved);
}

TEST(HugePages, NoSettingToReadIsUnknownNotNone) {
    EXPECT_EQ(malloc_huge_pages("", "glibc.malloc.hugetlb=1"), HugePages::unknown);
    EXPECT_EQ(malloc_huge_pages("always madvise never", std::nullopt), HugePages::unknown);
    EXPECT_EQ(malloc_huge_pages("[sometimes] never", std::nullopt), HugePages::unknown);
}

TEST(HugePages, EachAnswerHasItsOwnName) {
    EXPECT_STREQ(to_string(HugePages::always), "always");
    EXPECT_STREQ(to_string(HugePages::for_malloc), "malloc");
    EXPECT_STREQ(to_string(HugePages::none), "none");
    EXPECT_STREQ(to_string(HugePages::reserved), "reserved");
    EXPECT_STREQ(to_string(HugePages::unknown), "unknown");
}

TEST(HugePages, TheTunableIsAddedOnlyWhereNothingSaysOtherwise) {
    EXPECT_EQ(tunables_with_huge_pages(std::nullopt), "glibc.malloc.hugetlb=1");
    EXPECT_EQ(tunables_with_huge_pages(""), "glibc.malloc.hugetlb=1");
    EXPECT_EQ(tunables_with_huge_pages("glibc.malloc.arena_max=2"), "glibc.malloc.arena_max=2:glibc.malloc.hugetlb=1");
    EXPECT_EQ(tunables_with_huge_pages("glibc.malloc.hugetlb=0"), "glibc.malloc.hugetlb=0");
    // What the launcher hands its ranks, read back as they read it.
    EXPECT_EQ(malloc_huge_pages("always [madvise] never", tunables_with_huge_pages("glibc.malloc.arena_max=2")), HugePages::for_malloc);
}
