#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace ltlens {

// Bad input from the user (a file, a JSON field, a formula, a policy, a map). The message names
// the file, field, line or column; the CLI prints it as one line and exits with status 2.
class InputError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Bad input that is the user's own code failing (a Python environment's exception): the message is
// the one line a user reads; the details (a traceback) go to the log and the explorer's jobs
// panel.
class UserCodeError : public InputError {
public:
    UserCodeError(const std::string& line, std::string details)
        : InputError(line)
        , m_details(std::move(details))
    {}
    const std::string& details() const { return m_details; }

private:
    std::string m_details;
};

// A job was cancelled through its stop token before it finished.
class Cancelled : public std::runtime_error {
public:
    Cancelled()
        : std::runtime_error("cancelled")
    {}
};

} // namespace ltlens
