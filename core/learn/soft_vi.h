#pragma once

#include "fixed_point.h"
#include "soft_kernels.h"

#include <Eigen/Core>
#include <stop_token>
#include <vector>

namespace ltlens::learn {

// Settings of KL-to-uniform regularised soft value iteration:
//   Q(s,a) = sum_s' p(s'|s,a) [r(s,a,s') + gamma (1 - terminal) V(s')]
//   V(s)   = tau log( (1/|A|) sum_a exp(Q(s,a)/tau) ),   pi(a|s) = softmax(Q(s,.)/tau).
// Subtracting tau log|A| (the KL to the uniform policy) instead of adding an entropy bonus keeps
// finishing worth more than wandering forever (docs/learners.md).
struct SoftViConfig {
    double gamma = 0.99;
    double temperature = 0.003;
    FixedPointConfig solver;
    Kernels kernels = Kernels::Vectorised;
};

// A small explicit MDP: for each (state, action) a list of outcomes.
struct TabularMdp {
    struct Outcome {
        int next; // ignored when terminal
        double probability;
        double reward;
        bool terminal;
    };
    int stateCount = 0;
    int actionCount = 0;
    std::vector<std::vector<Outcome>> outcomes; // index s * actionCount + a

    std::vector<Outcome>& at(int s, int a)
    {
        return outcomes[static_cast<size_t>(s * actionCount + a)];
    }
    const std::vector<Outcome>& at(int s, int a) const
    {
        return outcomes[static_cast<size_t>(s * actionCount + a)];
    }
};

struct SoftViSolution {
    Eigen::VectorXd values;    // V(s)
    Eigen::MatrixXd logPolicy; // log pi(a|s), states x actions
    FixedPointStats stats;
};

SoftViSolution solveSoftVi(const TabularMdp& mdp, const SoftViConfig& config,
                           std::stop_token stop = {});

// Q values of an MDP for given V (one Bellman backup).
Eigen::MatrixXd qValues(const TabularMdp& mdp, const Eigen::VectorXd& v, double gamma);

// Soft value and log-policy of one state's Q row: V = tau logmeanexp(Q/tau).
double softValue(const double* q, int actions, double temperature);

// Expected undiscounted return of a policy over `horizon` steps from an initial distribution.
double expectedReturn(const TabularMdp& mdp, const Eigen::MatrixXd& logPolicy,
                      const std::vector<std::pair<int, double>>& initial, int horizon);

} // namespace ltlens::learn
