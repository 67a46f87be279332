#include "states_csv.h"

#include "csv.h"
#include "util/atomic_file.h"
#include "util/errors.h"

#include <algorithm>
#include <numeric>
#include <sstream>

namespace ltlens::store {

std::string statesCsv(const search::StateBreakdown& b, const search::StateCaptions& captions,
                      const std::vector<std::string>& predicateNames)
{
    std::ostringstream out;
    out << "rank,state,caption,weight,kl,contribution";
    for (const auto& p : predicateNames)
        out << ',' << csvField("rho " + p);
    for (const auto* who : {"target ", "candidate "})
        for (const auto& entry : captions.distributionEntries)
            out << ',' << csvField(who + entry);
    out << '\n';

    std::vector<size_t> rows(b.states.size());
    std::iota(rows.begin(), rows.end(), size_t{0});
    std::sort(rows.begin(), rows.end(), [&](size_t x, size_t y) {
        if (b.contribution[x] != b.contribution[y])
            return b.contribution[x] > b.contribution[y];
        return b.states[x] < b.states[y];
    });
    const size_t entries = captions.distributionEntries.size();
    int rank = 0;
    for (size_t r : rows) {
        const int s = b.states[r];
        out << ++rank << ',' << s << ',' << csvField(captions.describe ? captions.describe(s) : "")
            << ',' << csvNumber(b.weight[r]) << ',' << csvNumber(b.kl[r]) << ','
            << csvNumber(b.contribution[r]);
        for (size_t i = 0; i < predicateNames.size(); ++i)
            out << ','
                << (captions.robustness ? csvNumber(captions.robustness(s, static_cast<int>(i)))
                                        : "");
        for (const auto* distribution : {&b.targetProbabilities, &b.candidateProbabilities})
            for (size_t k = 0; k < entries; ++k) {
                const auto& row = (*distribution)[r];
                out << ',' << (k < row.size() ? csvNumber(row[k]) : "");
            }
        out << '\n';
    }
    return out.str();
}

void writeStatesCsv(const search::StateBreakdown& breakdown, const search::StateCaptions& captions,
                    const std::vector<std::string>& predicateNames,
                    const std::filesystem::path& file)
{
    writeFileAtomically(file, statesCsv(breakdown, captions, predicateNames));
}

} // namespace ltlens::store
