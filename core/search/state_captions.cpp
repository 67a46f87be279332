#include "state_captions.h"

#include "util/errors.h"

#include <vector>

namespace ltlens::search {

StateCaptions stateCaptions(const RunSetup& setup, int predicateCount)
{
    const auto views = setup.views;
    if (!views)
        throw InputError("the run has no states to describe");
    StateCaptions out;
    // A caption is asked for while a table paints: a Python environment that fails to replay the
    // state says so in the caption instead of taking the window down.
    out.describe = [views](int s) {
        try {
            return views->describeState(s);
        } catch (const std::exception& e) {
            return "(no caption: " + std::string(e.what()) + ")";
        }
    };
    out.robustness = [views, predicateCount](int s, int i) {
        std::vector<double> rho(static_cast<size_t>(predicateCount));
        views->predicateRobustness(s, rho);
        return rho.at(static_cast<size_t>(i));
    };
    // Discrete actions: one probability per action; box actions: each Gaussian's mean and
    // log-std per dimension (the breakdown's layout).
    const auto actions = views->actionNames();
    if (views->discreteActions()) {
        out.distributionEntries = actions;
        return out;
    }
    for (const auto& a : actions)
        out.distributionEntries.push_back("mean " + a);
    for (const auto& a : actions)
        out.distributionEntries.push_back("log_std " + a);
    return out;
}

} // namespace ltlens::search
