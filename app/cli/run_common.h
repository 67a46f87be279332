#pragma once

#include "experiment/experiment.h"
#include "search/run_setup.h"
#include "search/search_runner.h"

#include <CLI/CLI.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ltlens::cli {

// Options shared by the commands that run an experiment. loadWithSettings applies
// --memory-limit.
struct RunOptions {
    std::string experiment;
    std::string policy;
    std::vector<std::string> settings;
    int threads = 0; // 0: all cores
    bool quiet = false;
    bool trustPolicyCode = false; // run a TorchScript policy's code outside the allow-list
    std::string memoryLimit;      // --memory-limit, e.g. 8G; empty: LTLENS_MEMORY_LIMIT or 8 GiB
};

void addRunOptions(CLI::App* cmd, RunOptions& o);
// --seed's check: an integer from 0 to 9e18, refused with one short line (CLI11's own range
// check prints its bound with all 309 digits of the largest double).
CLI::Validator seedRange();
// One line on stderr for a setup whose target cannot rank candidates (RunSetup::uniformTarget).
// "wkl 1.234e-02", or for a run ranked by the optimality gap "gap 1.234e-02 (temperature 0.01)".
std::string scoreText(const search::CandidateEvaluation& e);

void warnAboutTarget(const search::RunSetup& setup);

// --store FILE.db / --no-store. Commands with --out default to DIR/store.db.
struct StoreChoice {
    std::string file;
    bool none = false;
};
void addStoreOptions(CLI::App* cmd, StoreChoice& o, bool hasOut);
std::optional<std::filesystem::path> storeFile(const StoreChoice& o, const std::string& out = {});
Experiment loadWithSettings(const RunOptions& o, const std::vector<std::string>& extra = {});
std::optional<std::filesystem::path> policyOverride(const RunOptions& o);
int threadCount(const RunOptions& o);
// InputError naming the option and the file unless the file can be written; checked before a
// long computation so that its result is not lost at the end. Leaves no new file behind.
void requireWritable(const std::string& file, const std::string& option);
// The same for an output folder (--out DIR), which it creates.
void requireOutputFolder(const std::string& folder);

// Progress on stderr: a redrawn bar on a terminal, plain lines otherwise.
class Progress {
public:
    explicit Progress(bool quiet);
    ~Progress();
    void setTotal(int total);
    void evaluated(const search::CandidateEvaluation& e, bool cached);
    void line(const std::string& text);

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

} // namespace ltlens::cli
