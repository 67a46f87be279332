// `ltlens-cli bench-learners`: PPO throughput on capture-the-flag (with the split between
// environment, forward passes and updates), which BLAS is loaded, and the cost of evaluating
// policy files on a batch of states. Benchmarks, not tests: nothing here passes or fails.
#include "commands.h"
#include "logic/parser.h"
#include "policy/policy_file.h"
#include "run_common.h"
#include "search/ctf_training.h"
#include "stop_signals.h"
#include "util/errors.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace ltlens::cli {

namespace {

double now()
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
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

void timePolicy(const char* label, const policy::TorchScriptPolicy& p,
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
    std::printf("  %s: median %.2f ms, min %.2f ms for %lld states\n", label, ms[ms.size() / 2],
                ms.front(), static_cast<long long>(obs.rows()));
}

} // namespace

Command addBenchLearnersCommand(CLI::App& app)
{
    struct Options {
        RunOptions run;
        std::string spec = "F(psi_ba_rf & !psi_ra_bf) & G(!psi_ba_ra | psi_ba_bt)";
        long long steps = 200000;
        bool paper = false;
    };
    auto o = std::make_shared<Options>();
    auto* cmd = app.add_subcommand(
        "bench-learners",
        "Measure PPO steps per second (per phase) and policy-file evaluation time");
    addRunOptions(cmd, o->run);
    cmd->add_option("--spec", o->spec, "formula PPO is trained for");
    cmd->add_option("--steps", o->steps, "environment steps of the PPO run")
        ->check(CLI::Range(1000LL, 100000000LL));
    cmd->add_flag("--paper", o->paper,
                  "the paper's PPO settings (25 envs, one batch of 50,000, 10 epochs)");
    return {
        cmd, [o]() {
            Experiment ex = loadWithSettings(o->run);
            if (ex.environment.type != "ctf")
                throw InputError(o->run.experiment +
                                 ": environment.type: this supports capture-the-flag only, not '" +
                                 ex.environment.type + "'");
            ex.learner.type = "ppo";
            if (o->paper)
                ex.learner.ppo = learn::paperCtfPpo();
            ex.learner.ppo.steps = o->steps;
            logic::Explanation spec;
            try {
                spec = logic::parseExplanation(o->spec, ex.predicates);
            } catch (const logic::ParseError& err) {
                throw InputError(std::string("--spec: ") + err.what());
            }
            std::printf("BLAS: %s\n", loadedBlas().c_str());
            auto model = search::loadCtfModel(ex, stopToken());
            auto product = std::make_shared<learn::CtfProduct>(*model, ex.predicates, stopToken());
            const auto& c = ex.learner.ppo;
            std::string hidden;
            for (int h : c.hidden)
                hidden += (hidden.empty() ? "" : "x") + std::to_string(h);
            std::printf("PPO on capture-the-flag, 1 thread: MLP %s, %d envs x %d steps per "
                        "rollout, minibatch %d, %d epochs\n",
                        hidden.c_str(), c.envs, c.rolloutSteps, c.minibatch, c.epochs);
            const auto trained = search::trainCtfPolicy(product, spec, ex.learner, ex.reward,
                                                        ex.learner.seed, stopToken());
            const auto& st = trained.trained.stats;
            const double other =
                std::max(0.0, st.seconds - st.envSeconds - st.forwardSeconds - st.updateSeconds);
            std::printf("  %lld steps in %.2f s: %.0f steps/s including updates\n",
                        static_cast<long long>(st.envSteps), st.seconds,
                        static_cast<double>(st.envSteps) / st.seconds);
            std::printf("  environment %.2f s (%.0f%%), forward %.2f s (%.0f%%), update %.2f s "
                        "(%.0f%%, %d minibatches), other %.2f s\n",
                        st.envSeconds, 100 * st.envSeconds / st.seconds, st.forwardSeconds,
                        100 * st.forwardSeconds / st.seconds, st.updateSeconds,
                        100 * st.updateSeconds / st.seconds, st.updates, other);
            std::printf("  environment alone: %.0f steps/s\n",
                        static_cast<double>(st.envSteps) / std::max(st.envSeconds, 1e-9));
            const auto episode = product->episodeStats(trained.labels, trained.logPolicy);
            std::printf(
                "  trained policy: expected return %.3f, P(goal) %.3f (exact, over all states)\n",
                episode.expectedReturn, episode.goalProbability);

            // Policy files on 10,000 states: the trained MLP, and the table policy when the
            // experiment has one.
            const int n = std::min(10000, model->stateCount());
            policy::ObservationBatch obs(n, env::ctf::kObservationSize);
            for (int s = 0; s < n; ++s)
                env::ctf::encodeObservation(
                    *model, model->state(s),
                    std::span<float>(obs.row(s).data(), env::ctf::kObservationSize));
            std::printf("policy evaluation, 1 thread:\n");
            const auto file = std::filesystem::temp_directory_path() / "ltlens-bench-ppo.pt";
            trained.trained.network->save(file);
            timePolicy(("PPO MLP " + hidden + " (loaded from a file)").c_str(),
                       policy::TorchScriptPolicy::load(file), obs);
            std::filesystem::remove(file);
            if (ex.target.policy)
                timePolicy("table policy (target file)",
                           policy::TorchScriptPolicy::load(*ex.target.policy), obs);
            return 0;
        }};
}

} // namespace ltlens::cli
