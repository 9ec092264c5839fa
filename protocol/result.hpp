#pragma once
// A value or the ProtocolError that prevented it (std::expected is C++23).

#include <utility>
#include <variant>

#include "protocol/error.hpp"

namespace hrr::protocol {

template <class T>
class Result {
public:
    Result(T value) : state_(std::move(value)) {}
    Result(ProtocolError error) : state_(std::move(error)) {}

    bool ok() const { return state_.index() == 0; }
    explicit operator bool() const { return ok(); }
    T& value() { return std::get<0>(state_); }
    const T& value() const { return std::get<0>(state_); }
    const ProtocolError& error() const { return std::get<1>(state_); }

private:
    std::variant<T, ProtocolError> state_;
};

}  // namespace hrr::protocol
