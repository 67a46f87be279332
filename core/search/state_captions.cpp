#include "state_captions.h"

#include "learn/ctf_product.h"
#include "util/errors.h"

#include <vector>

namespace ltlens::search {

StateCaptions stateCaptions(const RunSetup& setup, int predicateCount)
{
    StateCaptions out;
    if (const auto ctf = setup.ctf) {
        out.describe = [ctf](int s) {
            const auto st = ctf->model->state(s);
            const auto& cells = ctf->model->map().freeCells();
            const auto b = cells[static_cast<size_t>(st.blue)];
            const auto r = cells[static_cast<size_t>(st.red)];
            return "b(" + std::to_string(b.row) + "," + std::to_string(b.col) + ") r(" +
                   std::to_string(r.row) + "," + std::to_string(r.col) + ")" +
                   (st.redAlive ? "" : " dead");
        };
        out.robustness = [ctf](int s, int i) { return ctf->product->robustness(s, i); };
        out.distributionEntries = env::ctf::actionNames();
        return out;
    }
    if (const auto sampled = setup.sampled) {
        out.describe = [sampled](int s) { return sampled->describeState(s); };
        out.robustness = [sampled, predicateCount](int s, int i) {
            std::vector<double> rho(static_cast<size_t>(predicateCount));
            sampled->predicateRobustness(s, rho);
            return rho.at(static_cast<size_t>(i));
        };
        // Discrete actions: one probability per action; box actions: each Gaussian's mean and
        // log-std per dimension (the breakdown's layout).
        const auto actions = sampled->actionNames();
        if (sampled->discreteActions()) {
            out.distributionEntries = actions;
            return out;
        }
        for (const auto& a : actions)
            out.distributionEntries.push_back("mean " + a);
        for (const auto& a : actions)
            out.distributionEntries.push_back("log_std " + a);
        return out;
    }
    throw InputError("the run has no states to describe");
}

} // namespace ltlens::search
