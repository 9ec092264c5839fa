#include "common/memory/huge_pages.hpp"

#include <cstdlib>
#include <fstream>
#include <iterator>

namespace hrr::memory {

namespace {

constexpr std::string_view malloc_hugetlb = "glibc.malloc.hugetlb=";

// The value GLIBC_TUNABLES gives glibc.malloc.hugetlb (its entries are name=value, split by ':'), if any.
std::optional<std::string_view> hugetlb_value(std::string_view tunables) {
    std::optional<std::string_view> value;
    while (!tunables.empty()) {
        const auto end = tunables.find(':');
        const std::string_view entry = tunables.substr(0, end);
        if (entry.starts_with(malloc_hugetlb)) value = entry.substr(malloc_hugetlb.size());  // the last one counts, as in glibc
        if (end == std::string_view::npos) break;
        tunables.remove_prefix(end + 1);
    }
    return value;
}

// As glibc reads a number tunable: strtoul's way, base from the prefix (0x, 0), the rest ignored.
unsigned long tunable_number(std::string_view text) { return std::strtoul(std::string(text).c_str(), nullptr, 0); }

}  // namespace

HugePages malloc_huge_pages(std::string_view thp_enabled, std::optional<std::string_view> tunables) {
    const auto value = tunables ? hugetlb_value(*tunables) : std::nullopt;
    const unsigned long asked = value ? tunable_number(*value) : 0;
    if (asked >= 2) return HugePages::reserved;  // the HugeTLB pool, whatever THP says
    const auto open = thp_enabled.find('[');
    const auto close = thp_enabled.find(']', open == std::string_view::npos ? 0 : open);
    if (open == std::string_view::npos || close == std::string_view::npos) return HugePages::unknown;
    const std::string_view mode = thp_enabled.substr(open + 1, close - open - 1);
    if (mode == "always") return HugePages::always;
    if (mode == "never") return HugePages::none;
    if (mode != "madvise") return HugePages::unknown;
    return asked == 1 ? HugePages::for_malloc : HugePages::none;
}

HugePages malloc_huge_pages() {
    std::ifstream file("/sys/kernel/mm/transparent_hugepage/enabled");
    const std::string text{std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>()};
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    return malloc_huge_pages(text, tunables ? std::optional<std::string_view>(tunables) : std::nullopt);
}

const char* to_string(HugePages h) {
    switch (h) {
        case HugePages::always: return "always";
        case HugePages::for_malloc: return "malloc";
        case HugePages::none: return "none";
        case HugePages::reserved: return "reserved";
        case HugePages::unknown: break;
    }
    return "unknown";
}

std::string tunables_with_huge_pages(std::optional<std::string_view> tunables) {
    if (!tunables || tunables->empty()) return std::string(malloc_hugetlb) + "1";
    if (hugetlb_value(*tunables)) return std::string(*tunables);  // the operator's choice stands, 0 included
    return std::string(*tunables) + ":" + std::string(malloc_hugetlb) + "1";
}

}  // namespace hrr::memory
