#pragma once
// TLS set-up for the HRR/1 link (PROTOCOL.md §1: TLS 1.2 or later).

#include <boost/asio/ssl/context.hpp>
#include <memory>
#include <string>

namespace hrr::protocol {

struct TlsFiles {
    std::string certificate;  // PEM chain presented to the peer; may be empty for a connecting side
    std::string private_key;  // PEM
    std::string ca;           // PEM bundle to verify the peer against; empty: peer is not verified
    bool enabled() const { return !certificate.empty() || !ca.empty(); }
};

// Throws std::runtime_error with the file and OpenSSL's reason when a file
// cannot be used, so that a daemon refuses to start instead of failing later.
std::shared_ptr<boost::asio::ssl::context> make_tls_context(const TlsFiles& files);

}  // namespace hrr::protocol
