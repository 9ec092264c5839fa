#include "gateway/status/access_token.hpp"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <openssl/rand.h>

#include <cctype>
#include <charconv>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace hrr::gateway {

namespace {

std::string_view trimmed(std::string_view s) {
    const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; };
    while (!s.empty() && space(s.front())) s.remove_prefix(1);
    while (!s.empty() && space(s.back())) s.remove_suffix(1);
    return s;
}

bool equal_ignoring_case(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
    return true;
}

std::string hex(const unsigned char* bytes, std::size_t n) {
    static constexpr char digits[] = "0123456789abcdef";
    std::string out;
    out.reserve(2 * n);
    for (std::size_t i = 0; i < n; ++i) {
        out += digits[bytes[i] >> 4];
        out += digits[bytes[i] & 15];
    }
    return out;
}

std::int64_t seconds_of(AccessToken::Clock::time_point t) { return std::chrono::duration_cast<std::chrono::seconds>(t.time_since_epoch()).count(); }

}  // namespace

AccessToken AccessToken::from_file(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw std::runtime_error("status.token_file: cannot read " + file.string());
    std::ostringstream content;
    content << in.rdbuf();
    const std::string text = content.str();
    if (trimmed(text).empty()) throw std::runtime_error("status.token_file: " + file.string() + " holds no token");
    return AccessToken(trimmed(text));
}

AccessToken::AccessToken(std::string_view token) : digest_(digest(token)) {
    if (RAND_bytes(cookie_key_.data(), int(cookie_key_.size())) != 1) throw std::runtime_error("no random bytes for the cookie key");
}

AccessToken::Digest AccessToken::digest(std::string_view bytes) {
    Digest d{};
    unsigned int size = 0;
    if (EVP_Digest(bytes.data(), bytes.size(), d.data(), &size, EVP_sha256(), nullptr) != 1 || size != d.size())
        throw std::runtime_error("SHA-256 failed");
    return d;
}

AccessToken::Digest AccessToken::mac(std::string_view bytes) const {
    Digest d{};
    unsigned int size = 0;
    if (!HMAC(EVP_sha256(), cookie_key_.data(), int(cookie_key_.size()), reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(),
              d.data(), &size) ||
        size != d.size())
        throw std::runtime_error("HMAC-SHA-256 failed");
    return d;
}

std::string AccessToken::cookie_for(std::int64_t expiry_s) const {
    const std::string expiry = std::to_string(expiry_s);
    const Digest m = mac(expiry);
    return expiry + "." + hex(m.data(), m.size());
}

bool AccessToken::matches(std::string_view candidate) const {
    const Digest d = digest(candidate);
    return CRYPTO_memcmp(d.data(), digest_.data(), d.size()) == 0;
}

Presented AccessToken::judge_authorization(std::string_view header) const {
    header = trimmed(header);
    if (header.empty()) return Presented::none;
    const auto space = header.find(' ');
    if (space == std::string_view::npos || !equal_ignoring_case(header.substr(0, space), "bearer")) return Presented::wrong;
    return matches(trimmed(header.substr(space + 1))) ? Presented::right : Presented::wrong;
}

Presented AccessToken::judge_cookie_header(std::string_view header, Clock::time_point now) const {
    const std::int64_t now_s = seconds_of(now);
    const std::int64_t lifetime_s = std::chrono::duration_cast<std::chrono::seconds>(cookie_lifetime).count();
    bool valid = false;
    while (!header.empty()) {
        const auto end = header.find(';');
        const std::string_view pair = trimmed(header.substr(0, end));
        header = end == std::string_view::npos ? std::string_view{} : header.substr(end + 1);
        const auto equals = pair.find('=');
        if (equals == std::string_view::npos || pair.substr(0, equals) != cookie_name) continue;
        const std::string_view value = pair.substr(equals + 1);
        const std::string_view digits = value.substr(0, value.find('.'));
        std::int64_t expiry = 0;
        const auto [at, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), expiry);
        if (ec != std::errc() || at != digits.data() + digits.size()) continue;
        // Each cookie of ours is compared whole, in constant time for its length.
        const std::string expected = cookie_for(expiry);
        const bool made_here = value.size() == expected.size() && CRYPTO_memcmp(value.data(), expected.data(), expected.size()) == 0;
        valid |= made_here && expiry > now_s && expiry - now_s <= lifetime_s;
    }
    return valid ? Presented::right : Presented::none;
}

std::string AccessToken::set_cookie_value(Clock::time_point now) const {
    const auto lifetime_s = std::chrono::duration_cast<std::chrono::seconds>(cookie_lifetime).count();
    return std::string(cookie_name) + "=" + cookie_for(seconds_of(now) + lifetime_s) +
           "; HttpOnly; SameSite=Strict; Path=/; Max-Age=" + std::to_string(lifetime_s);
}

}  // namespace hrr::gateway
