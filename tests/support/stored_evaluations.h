#pragma once
// How many evaluations a run store holds over all its runs, read without writing to it: what a
// run that failed midway must have kept.
#include "store/run_store.h"

#include <QString>

namespace ltlens::testing {

inline int storedEvaluations(const QString& storeFile)
{
    store::StoreOptions readOnly;
    readOnly.readOnly = true;
    const store::RunStore st(storeFile.toStdString(), readOnly);
    int evaluations = 0;
    for (const auto& run : st.runs())
        evaluations += run.evaluations;
    return evaluations;
}

} // namespace ltlens::testing
