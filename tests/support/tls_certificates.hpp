#pragma once
// A throwaway self-signed certificate for TLS tests, made with OpenSSL at run
// time so that nothing in the repository expires.

#include <filesystem>
#include <string>

namespace hrr::test {

struct TestCertificate {
    std::filesystem::path certificate;  // PEM, also usable as its own CA bundle
    std::filesystem::path private_key;  // PEM
};

TestCertificate make_self_signed_certificate(const std::filesystem::path& directory, const std::string& common_name);

}  // namespace hrr::test
