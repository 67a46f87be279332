#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

namespace ltlens {

// The bytes of a user's input file, read only when it is a regular file of at most maxBytes:
// anything else throws InputError with one line naming the file ("board.txt: not a regular file
// (a FIFO)", "exp.json: 80 MiB is larger than the 16 MiB limit for experiment files"). A FIFO is
// never opened (opening one blocks until a writer appears) and a device is never read. `what`
// names the kind of file in the messages ("experiment", "map", "policy").
std::string readInputFile(const std::filesystem::path& path, const std::string& what,
                          std::uintmax_t maxBytes);
// The same checks without reading, for files that a library opens by path (stat only; the
// file is not opened).
void checkInputFile(const std::filesystem::path& path, const std::string& what,
                    std::uintmax_t maxBytes);

} // namespace ltlens
