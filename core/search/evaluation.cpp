#include "evaluation.h"

#include "logic/printers.h"

namespace ltlens::search {

CandidateEvaluation twinCopy(const CandidateEvaluation& twin, const logic::Explanation& e,
                             const std::vector<std::string>& names, double seconds)
{
    CandidateEvaluation r = twin;
    r.canonical = logic::canonicalize(e);
    r.key = logic::canonicalKey(r.canonical);
    r.spec = logic::toReference(r.canonical, names);
    r.seconds = r.solveSeconds = seconds;
    r.returnSeconds = r.klSeconds = 0.0;
    return r;
}

} // namespace ltlens::search
