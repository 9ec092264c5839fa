#pragma once
// status.token_file (CONFIG.md §5): the secret every request to the status
// endpoint must carry, as `Authorization: Bearer <token>` or as the cookie
// that `GET /?token=<token>` sets. The token is compared in constant time as
// a SHA-256 digest, so neither its bytes nor its length leak through timing.
// The cookie is not derived from the token: it is an HMAC of its expiry under
// a key made at start, so a cookie copied from a browser is worth 12 hours at
// most and nothing once the gateway restarts, and it tells nothing of the token.

#include <array>
#include <chrono>
#include <filesystem>
#include <string>
#include <string_view>

namespace hrr::gateway {

// What a request's credentials amount to: none given, the right one, or a wrong one (an attempt).
enum class Presented { none, right, wrong };

class AccessToken {
public:
    using Clock = std::chrono::steady_clock;
    static constexpr std::chrono::hours cookie_lifetime{12};

    // The file's content without surrounding whitespace. Throws std::runtime_error when the file
    // cannot be read or holds no token.
    static AccessToken from_file(const std::filesystem::path& file);
    // The cookie key comes from OpenSSL's random generator.
    explicit AccessToken(std::string_view token);

    bool matches(std::string_view candidate) const;
    // An `Authorization` header value: "Bearer <token>" (the scheme in any case); none when empty.
    Presented judge_authorization(std::string_view header) const;
    // A `Cookie` header value: right when one of its cookies is ours and valid at `now`, none otherwise.
    // A cookie of another key (this gateway before a restart, another gateway of this host) or an
    // expired one is what a browser left open sends at every poll: it is no try at the token, and an
    // HMAC cannot be guessed, so it never counts towards a lockout.
    Presented judge_cookie_header(std::string_view header, Clock::time_point now) const;  // right or none
    // What `GET /?token=` sets: "hrr_token=<expiry>.<hmac>; HttpOnly; SameSite=Strict; Path=/; Max-Age=43200".
    std::string set_cookie_value(Clock::time_point now) const;

    static constexpr std::string_view cookie_name = "hrr_token";

private:
    using Digest = std::array<unsigned char, 32>;
    static Digest digest(std::string_view bytes);
    Digest mac(std::string_view bytes) const;
    std::string cookie_for(std::int64_t expiry_s) const;
    Digest digest_;
    Digest cookie_key_{};
};

}  // namespace hrr::gateway
