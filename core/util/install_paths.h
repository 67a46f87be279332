#pragma once

// Where ltlens finds what it ships (docs/install.md): the bundled experiments, maps, policies and
// examples, and the folder of installed environment plugins. Everything is found relative to the
// running program, so an install prefix or an unpacked package works without the source tree.

#include <filesystem>
#include <string>
#include <vector>

namespace ltlens {

// The folder of the running program (/proc/self/exe), empty when it cannot be read.
std::filesystem::path programDirectory();

// The folder holding experiments/, maps/ and policies/: $LTLENS_DATA_DIR when set, else
// PREFIX/share/ltlens for a program in PREFIX/bin, else the source tree's resources/ of a program
// run from its build tree. Empty when none of them exists.
std::filesystem::path bundledDataDirectory();

// PREFIX/lib/ltlens/plugins for a program in PREFIX/bin, where an installed package keeps its
// environment plugins; empty when that folder does not exist.
std::filesystem::path installedPluginDirectory();

// The bundled experiment called `name` ("ctf_paper" or "ctf_paper.json"), or empty when there is
// none (or `name` is a path).
std::filesystem::path bundledExperiment(const std::string& name);

// Every bundled experiment, sorted by file name.
std::vector<std::filesystem::path> bundledExperiments();

} // namespace ltlens
