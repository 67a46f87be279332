// Capture-the-flag's learner benchmark (bench-learners): PPO throughput with the split between
// environment, forward passes and updates, which BLAS is loaded, and the cost of evaluating
// policy files on a batch of states. A benchmark, not a test: nothing here passes or fails.
#include "env/ctf/ctf_hooks.h"
#include "env/ctf/ctf_setup.h"
#include "env/ctf/ctf_training.h"
#include "logic/parser.h"
#include "policy/policy_file.h"
#include "util/errors.h"

#include <algorithm>
#include <chrono>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <ostream>

namespace ltlens::env::ctf {

namespace {

double now()
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

void print(std::ostream& out, const char* format, ...) __attribute__((format(printf, 2, 3)));
void print(std::ostream& out, const char* format, ...)
{
    char line[512];
    va_list args;
    va_start(args, format);
    std::vsnprintf(line, sizeof line, format, args);
    va_end(args);
    out << line;
}

// The paper's PPO settings for capture-the-flag: 25 environments, one batch of 50,000, 10
// epochs, entropy coefficient 0.1, 500k steps, 3 replicates.
learn::PpoConfig paperPpo()
{
    learn::PpoConfig c;
    c.steps = 500000;
    c.envs = 25;
    c.rolloutSteps = 2000;
    c.minibatch = 50000;
    c.epochs = 10;
    c.entropyCoef = 0.1;
    c.replicates = 3;
    return c;
}

// The BLAS library this process loaded (Debian switches libblas.so.3 with alternatives).
std::string loadedBlas()
{
    std::ifstream maps("/proc/self/maps");
    std::string line, found = "unknown";
    while (std::getline(maps, line)) {
        const auto slash = line.find('/');
        if (slash == std::string::npos)
            continue;
        const std::string path = line.substr(slash);
        if (path.find("libblas.so") != std::string::npos ||
            path.find("libopenblas") != std::string::npos) {
            std::error_code ec;
            found = std::filesystem::canonical(path, ec).string();
            if (path.find("libblas.so") != std::string::npos)
                return found;
        }
    }
    return found;
}

void timePolicy(std::ostream& out, const std::string& label, const policy::TorchScriptPolicy& p,
                const policy::ObservationBatch& obs)
{
    std::vector<double> ms;
    for (int rep = 0; rep < 15; ++rep) {
        const double t0 = now();
        const auto lp = p.logProbabilities(obs);
        ms.push_back((now() - t0) * 1e3);
        if (lp.rows() != obs.rows())
            throw std::logic_error("bench: wrong output size");
    }
    std::sort(ms.begin(), ms.end());
    print(out, "  %s: median %.2f ms, min %.2f ms for %lld states\n", label.c_str(),
          ms[ms.size() / 2], ms.front(), static_cast<long long>(obs.rows()));
}

void printTraining(std::ostream& out, const learn::TrainStats& st)
{
    const double other =
        std::max(0.0, st.seconds - st.envSeconds - st.forwardSeconds - st.updateSeconds);
    print(out, "  %lld steps in %.2f s: %.0f steps/s including updates\n",
          static_cast<long long>(st.envSteps), st.seconds,
          static_cast<double>(st.envSteps) / st.seconds);
    print(out,
          "  environment %.2f s (%.0f%%), forward %.2f s (%.0f%%), update %.2f s (%.0f%%, %d "
          "minibatches), other %.2f s\n",
          st.envSeconds, 100 * st.envSeconds / st.seconds, st.forwardSeconds,
          100 * st.forwardSeconds / st.seconds, st.updateSeconds,
          100 * st.updateSeconds / st.seconds, st.updates, other);
    print(out, "  environment alone: %.0f steps/s\n",
          static_cast<double>(st.envSteps) / std::max(st.envSeconds, 1e-9));
}

} // namespace

void benchLearners(const Experiment& experiment, const search::LearnerBenchOptions& options,
                   std::ostream& out, std::stop_token stop)
{
    Experiment ex = experiment;
    ex.learner.type = "ppo";
    if (options.paperSettings)
        ex.learner.ppo = paperPpo();
    ex.learner.ppo.steps = options.steps;
    // The paper's experiment's formula, over the shipped predicates, unless one is given.
    const std::string text = options.spec.empty()
                                 ? "F(psi_ba_rf & !psi_ra_bf) & G(!psi_ba_ra | psi_ba_bt)"
                                 : options.spec;
    logic::Explanation spec;
    try {
        spec = logic::parseExplanation(text, ex.predicates);
    } catch (const logic::ParseError& err) {
        throw InputError(std::string("--spec: ") + err.what());
    }
    print(out, "BLAS: %s\n", loadedBlas().c_str());
    auto model = search::loadCtfModel(ex, stop);
    auto product = std::make_shared<learn::CtfProduct>(*model, ex.predicates, stop);
    const auto& c = ex.learner.ppo;
    std::string hidden;
    for (int h : c.hidden)
        hidden += (hidden.empty() ? "" : "x") + std::to_string(h);
    print(out,
          "PPO on capture-the-flag, 1 thread: MLP %s, %d envs x %d steps per rollout, "
          "minibatch %d, %d epochs\n",
          hidden.c_str(), c.envs, c.rolloutSteps, c.minibatch, c.epochs);
    const auto trained =
        search::trainCtfPolicy(product, spec, ex.learner, ex.reward, ex.learner.seed, stop);
    printTraining(out, trained.trained.stats);
    const auto episode = product->episodeStats(trained.labels, trained.logPolicy);
    print(out, "  trained policy: expected return %.3f, P(goal) %.3f (exact, over all states)\n",
          episode.expectedReturn, episode.goalProbability);

    // Policy files on 10,000 states: the trained MLP, and the table policy when the experiment
    // has one.
    const int n = std::min(10000, model->stateCount());
    policy::ObservationBatch obs(n, kObservationSize);
    for (int s = 0; s < n; ++s)
        encodeObservation(*model, model->state(s),
                          std::span<float>(obs.row(s).data(), kObservationSize));
    print(out, "policy evaluation, 1 thread:\n");
    const auto file = std::filesystem::temp_directory_path() / "ltlens-bench-ppo.pt";
    trained.trained.network->save(file);
    timePolicy(out, "PPO MLP " + hidden + " (loaded from a file)",
               policy::TorchScriptPolicy::load(file), obs);
    std::filesystem::remove(file);
    if (ex.target.policy)
        timePolicy(out, "table policy (target file)",
                   policy::TorchScriptPolicy::load(*ex.target.policy), obs);
}

} // namespace ltlens::env::ctf
