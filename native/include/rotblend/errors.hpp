// Errors the core raises on bad input. The Python binding maps InputError to ValueError.
#pragma once

#include <stdexcept>
#include <string>

namespace rotblend {

// Bad input from the caller: the message names the argument and, where there is one, the first
// offending index.
struct InputError : std::invalid_argument {
    using std::invalid_argument::invalid_argument;
};

}  // namespace rotblend
