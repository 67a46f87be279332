#pragma once

// Where the details of the user's own code failing go (a Python environment's traceback), so that
// an error stays one line on the terminal and the full story is still at hand.

#include <filesystem>
#include <string>

namespace ltlens {

// $LTLENS_LOG_DIR, else $XDG_STATE_HOME/ltlens, else ~/.local/state/ltlens; the file python.log.
std::filesystem::path userCodeLogFile();

// Appends a dated entry (the one-line error, then the details) and returns the log's path; empty
// when the log cannot be written (the error itself still reaches the user).
std::filesystem::path appendToUserCodeLog(const std::string& line, const std::string& details);

} // namespace ltlens
