#pragma once

#include <cstddef>
#include <memory>
#include <string>

namespace ltlens::policy {

// Bounds what LibTorch may allocate on this thread while it lives, and until when: a policy's
// forward that asks for more memory, or still allocates after the deadline, fails with a
// LibTorch error, and reason() then says which limit it hit. Allocations on other threads are
// not affected. Nests: the innermost budget applies.
class ForwardBudget {
public:
    // seconds <= 0: no deadline.
    ForwardBudget(std::size_t maxBytes, double seconds);
    ~ForwardBudget();
    ForwardBudget(const ForwardBudget&) = delete;
    ForwardBudget& operator=(const ForwardBudget&) = delete;

    // "" while no limit was hit; else e.g. "it needs more than 256 MB".
    std::string reason() const;
    // False when LibTorch's CPU allocator could not be replaced (the budget then bounds nothing).
    static bool available();

    struct State;

private:
    std::shared_ptr<State> m_state;
    std::shared_ptr<State> m_previous;
};

} // namespace ltlens::policy
