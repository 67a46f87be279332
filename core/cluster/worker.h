#pragma once

#include "channel.h"
#include "input_bundle.h"
#include "logic/predicate.h"
#include "search/evaluation.h"

#include <functional>
#include <memory>
#include <stop_token>
#include <vector>

namespace ltlens::cluster {

// What a worker evaluates with, built from the inputs rank 0 sent.
struct WorkerSetup {
    std::shared_ptr<const search::Evaluator> evaluator;
    logic::PredicateSet predicates;
    int threads = 1;
    // What the worker read (inputsOf), compared with what rank 0 read.
    std::vector<InputFile> inputs;
    // What the evaluator refers to and must outlive it (the experiment, the run's setup).
    std::shared_ptr<const void> keepAlive;
};
// Throws InputError (one line) when the inputs do not make a run.
using BuildWorker = std::function<WorkerSetup(const InputBundle&)>;

// The life of a worker rank: waits for the inputs (or the end of the job), builds its evaluator,
// says it is ready (or why it cannot work: another program, other inputs, bad input), then
// evaluates the candidates rank 0 sends, `threads` at a time, until rank 0 ends the job.
// Returns the exit status rank 0 ended the job with. Cancelled on `stop`.
int serveCandidates(Channel& channel, const BuildWorker& build, std::stop_token stop = {});
// A worker with nothing to evaluate (a command that runs on rank 0 alone): waits until rank 0
// ends the job, and returns the status it ends it with.
int awaitJobEnd(Channel& channel, std::stop_token stop = {});

} // namespace ltlens::cluster
