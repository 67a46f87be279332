#pragma once

#include "experiment/experiment.h"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace ltlens::cluster {

// A file a run reads, by what it is to the run ("experiment", "policy", "plugin", "setting
// map", "python sources"), with its SHA-256; `bytes` travel only in a bundle.
struct InputFile {
    std::string role;
    std::string path; // absolute, on the rank that read it
    std::string sha256;
    std::string bytes;
};

// What rank 0 sends every worker before the job starts, so that no shared file system is
// needed: the program's identity and the bytes of every file the run reads.
struct InputBundle {
    std::string program; // programIdentity() of rank 0
    std::vector<InputFile> files;
};

// The files a run of `experiment` reads, with their hashes (bytes left empty): the experiment
// file, the target's policy (`policy` overrides the experiment's), a plugin, the built-in's file
// settings (a map, an MDP file) and, for a Python environment, the hash of its sources. Read
// with the same checks as the run's own reads (InputError naming the file).
std::vector<InputFile> inputsOf(const Experiment& experiment,
                                const std::optional<std::filesystem::path>& policy);
// inputsOf with each file's bytes (all but the Python sources, which are a folder).
InputBundle bundleOf(const Experiment& experiment,
                     const std::optional<std::filesystem::path>& policy);

nlohmann::json toJson(const InputBundle& bundle);
// InputError when a file's bytes do not have the hash rank 0 sent with them.
InputBundle bundleFromJson(const nlohmann::json& j);

// Writes every file of the bundle below `root`, at its absolute path on rank 0, so that the
// experiment's relative references land on the copies. Returns where `path` was written.
void stageBundle(const InputBundle& bundle, const std::filesystem::path& root);
std::filesystem::path stagedPath(const std::filesystem::path& root, const std::string& path);

// The version of this program and the SHA-256 of its executable: ranks that differ in it would
// not compute the same numbers.
std::string programIdentity();

// One line when what a worker read differs from what rank 0 read (a role missing on either side,
// or another hash), naming the role and both paths; empty when they agree.
std::string compareInputs(const std::vector<InputFile>& rank0, const std::vector<InputFile>& here);

} // namespace ltlens::cluster
