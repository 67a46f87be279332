#pragma once

#include <stdexcept>
#include <string>

namespace ltlens {

// Bad input from the user (a file, a JSON field, a formula, a policy, a map). The message names
// the file, field, line or column; the CLI prints it as one line and exits with status 2.
class InputError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// A job was cancelled through its stop token before it finished.
class Cancelled : public std::runtime_error {
public:
    Cancelled()
        : std::runtime_error("cancelled")
    {
    }
};

} // namespace ltlens
