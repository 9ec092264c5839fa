#pragma once
// status.token_file (CONFIG.md §5): the secret every request to the status
// endpoint must carry, as `Authorization: Bearer <token>` or as the cookie
// that `GET /?token=<token>` sets. Both are compared in constant time, as
// SHA-256 digests, so neither the token's bytes nor its length leak through
// timing. The cookie holds the token's digest, not the token.

#include <array>
#include <filesystem>
#include <string>
#include <string_view>

namespace hrr::gateway {

class AccessToken {
public:
    // The file's content without surrounding whitespace. Throws std::runtime_error when the file
    // cannot be read or holds no token.
    static AccessToken from_file(const std::filesystem::path& file);
    explicit AccessToken(std::string_view token);

    bool matches(std::string_view candidate) const;
    // An `Authorization` header value: "Bearer <token>" (the scheme in any case).
    bool matches_authorization(std::string_view header) const;
    // A `Cookie` header value: true when one of its cookies is ours with the right value.
    bool matches_cookie_header(std::string_view header) const;
    // What `GET /?token=` sets: "hrr_token=<hex digest>; HttpOnly; SameSite=Strict; Path=/".
    std::string set_cookie_value() const;

    static constexpr std::string_view cookie_name = "hrr_token";

private:
    using Digest = std::array<unsigned char, 32>;
    static Digest digest(std::string_view bytes);
    Digest digest_;
    std::string cookie_;  // the digest in hex
};

}  // namespace hrr::gateway
