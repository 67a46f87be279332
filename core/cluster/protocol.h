#pragma once

#include "search/evaluation.h"

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace ltlens::cluster {

// What a message is. Rank 0 sends the inputs, the candidates, cancellations and the end of the
// job; a worker answers with its readiness (or why it cannot work) and evaluations (or why a
// candidate failed).
enum Tag : int {
    kInputs = 1,      // rank 0 -> worker: the InputBundle
    kQuit = 2,        // rank 0 -> worker: {"status": exit status}; the job is over
    kReady = 3,       // worker -> rank 0: {"threads": n}
    kSetupFailed = 4, // worker -> rank 0: {"status": exit status, "message": one line}
    kRequest = 5,     // rank 0 -> worker: {"id": n, "spec": candidate}
    kResult = 6,      // worker -> rank 0: {"id": n, "evaluation": ...}
    kFailed = 7,      // worker -> rank 0: {"id": n, "kind": FailureKind, "message": one line}
    kCancel = 8,      // rank 0 -> worker: {"id": n}
};

enum class FailureKind { Input = 2, Internal = 1, Cancelled = 3 };

// CBOR keeps every double's bits, NaN included.
std::string encode(const nlohmann::json& j);
// InputError naming `what` when the bytes are not a message.
nlohmann::json decode(const std::string& bytes, const std::string& what);

// An evaluation with everything a run keeps of it (the learning curves too), bit for bit.
nlohmann::json evaluationToWire(const search::CandidateEvaluation& e,
                                const std::vector<std::string>& names);
search::CandidateEvaluation evaluationFromWire(const nlohmann::json& j,
                                               const std::vector<std::string>& names);

} // namespace ltlens::cluster
