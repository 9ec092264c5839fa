#include "gateway/status/access_token.hpp"

#include <openssl/crypto.h>
#include <openssl/evp.h>

#include <cctype>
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
    static constexpr char hex[] = "0123456789abcdef";
    for (unsigned char b : digest_) {
        cookie_ += hex[b >> 4];
        cookie_ += hex[b & 15];
    }
}

AccessToken::Digest AccessToken::digest(std::string_view bytes) {
    Digest d{};
    unsigned int size = 0;
    if (EVP_Digest(bytes.data(), bytes.size(), d.data(), &size, EVP_sha256(), nullptr) != 1 || size != d.size())
        throw std::runtime_error("SHA-256 failed");
    return d;
}

bool AccessToken::matches(std::string_view candidate) const {
    const Digest d = digest(candidate);
    return CRYPTO_memcmp(d.data(), digest_.data(), d.size()) == 0;
}

bool AccessToken::matches_authorization(std::string_view header) const {
    header = trimmed(header);
    const auto space = header.find(' ');
    if (space == std::string_view::npos || !equal_ignoring_case(header.substr(0, space), "bearer")) return false;
    return matches(trimmed(header.substr(space + 1)));
}

bool AccessToken::matches_cookie_header(std::string_view header) const {
    bool found = false;
    while (!header.empty()) {
        const auto end = header.find(';');
        const std::string_view pair = trimmed(header.substr(0, end));
        header = end == std::string_view::npos ? std::string_view{} : header.substr(end + 1);
        const auto equals = pair.find('=');
        if (equals == std::string_view::npos || pair.substr(0, equals) != cookie_name) continue;
        const std::string_view value = pair.substr(equals + 1);
        // Every cookie of ours is looked at, each in constant time for its length.
        found |= value.size() == cookie_.size() && CRYPTO_memcmp(value.data(), cookie_.data(), cookie_.size()) == 0;
    }
    return found;
}

std::string AccessToken::set_cookie_value() const { return std::string(cookie_name) + "=" + cookie_ + "; HttpOnly; SameSite=Strict; Path=/"; }

}  // namespace hrr::gateway
