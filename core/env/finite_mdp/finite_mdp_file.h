#pragma once

// The finite-MDP file format, version 1 (docs/finite-mdp-format.md): a JSON header followed by
// little-endian arrays, so that a model of millions of transitions loads with one read per array.

#include <ltlens/environment.h>

#include <filesystem>
#include <iosfwd>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace ltlens::env::finite_mdp {

inline constexpr const char* kMagic = "ltlens-finite-mdp 1";

// Everything a file holds: the model (without its view functions) and what the environment
// shows of it.
struct FiniteMdpData {
    std::shared_ptr<FiniteModel> model;
    std::vector<Feature> features;
    std::vector<std::string> stateNames; // empty or one per state
    std::vector<std::string> gridRows;   // empty: no grid
    std::map<char, std::string> gridRoles;
    std::vector<double> position; // empty or (x, y) per state
    std::string title;
    std::string description;
};

// Reads and checks a file: InputError naming the file and the field, array or index for anything
// malformed, and for a model larger than the memory limit. Nothing is kept of a refused file.
FiniteMdpData readFiniteMdpFile(const std::filesystem::path& file);
// The same from a stream; `file` names it in messages.
FiniteMdpData readFiniteMdp(std::istream& in, const std::string& file);

// Writes `data` in the format (for tests, benchmarks and converters written in C++). InputError
// naming the file when it cannot be written.
void writeFiniteMdpFile(const std::filesystem::path& file, const FiniteMdpData& data);

} // namespace ltlens::env::finite_mdp
