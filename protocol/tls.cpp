#include "protocol/tls.hpp"

#include <stdexcept>

namespace hrr::protocol {

std::shared_ptr<boost::asio::ssl::context> make_tls_context(const TlsFiles& files) {
    namespace ssl = boost::asio::ssl;
    auto context = std::make_shared<ssl::context>(ssl::context::tls);
    context->set_options(ssl::context::default_workarounds | ssl::context::no_sslv2 | ssl::context::no_sslv3 |
                         ssl::context::no_tlsv1 | ssl::context::no_tlsv1_1 | ssl::context::single_dh_use);
    auto attempt = [](const std::string& what, const std::string& file, auto&& action) {
        try {
            action();
        } catch (const std::exception& e) {
            throw std::runtime_error("TLS " + what + " '" + file + "': " + e.what());
        }
    };
    if (!files.certificate.empty()) {
        attempt("certificate", files.certificate, [&] { context->use_certificate_chain_file(files.certificate); });
        attempt("private key", files.private_key, [&] { context->use_private_key_file(files.private_key, ssl::context::pem); });
    }
    if (!files.ca.empty()) {
        attempt("CA bundle", files.ca, [&] { context->load_verify_file(files.ca); });
        context->set_verify_mode(ssl::verify_peer | ssl::verify_fail_if_no_peer_cert);
    } else {
        context->set_verify_mode(ssl::verify_none);
    }
    return context;
}

}  // namespace hrr::protocol
