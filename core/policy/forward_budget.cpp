// A budget on LibTorch's CPU allocations. Kept free of C++20 like torchscript_policy.cpp.
#include "forward_budget.h"

#include <atomic>
#include <chrono>
#include <mutex>
#include <unordered_map>

#include <c10/core/CPUAllocator.h>
#include <c10/util/Exception.h>

namespace ltlens::policy {

struct ForwardBudget::State {
    std::size_t maxBytes = 0;
    std::chrono::steady_clock::time_point deadline;
    bool hasDeadline = false;
    double seconds = 0.0;
    std::atomic<std::size_t> used{0};
    std::string reason;
};

namespace {

// The innermost budget of this thread. Shared, because its state must outlive the budget: a
// tensor allocated under it may be freed later.
thread_local std::shared_ptr<ForwardBudget::State> tCurrent;

struct Allocation {
    c10::DeleterFnPtr deleter;
    std::size_t bytes;
    std::shared_ptr<ForwardBudget::State> state;
};

// Never destroyed: a tensor counted by a budget may be freed during static destruction.
std::mutex& allocationsMutex()
{
    static auto* mutex = new std::mutex;
    return *mutex;
}
std::unordered_map<void*, Allocation>& allocations()
{
    static auto* map = new std::unordered_map<void*, Allocation>;
    return *map;
}

void releaseCounted(void* data)
{
    Allocation a;
    {
        const std::lock_guard<std::mutex> lock(allocationsMutex());
        auto it = allocations().find(data);
        if (it == allocations().end())
            return;
        a = std::move(it->second);
        allocations().erase(it);
    }
    a.state->used -= a.bytes;
    a.deleter(data);
}

std::string megabytes(std::size_t bytes)
{
    return std::to_string((bytes + (1u << 20) - 1) >> 20) + " MB";
}

// Wraps the allocator LibTorch had. The data pointer stays its own context, as LibTorch's
// raw_allocate requires, so the bookkeeping lives in a side table.
class BudgetAllocator final : public c10::Allocator {
public:
    explicit BudgetAllocator(c10::Allocator* base)
        : m_base(base)
    {}

    c10::DataPtr allocate(std::size_t n) const override
    {
        ForwardBudget::State* s = tCurrent.get();
        if (s == nullptr)
            return m_base->allocate(n);
        if (s->hasDeadline && std::chrono::steady_clock::now() > s->deadline) {
            s->reason = "it ran longer than " + std::to_string(static_cast<int>(s->seconds)) + " s";
            TORCH_CHECK(false, "ltlens: the policy ", s->reason);
        }
        if (s->used + n > s->maxBytes) {
            s->reason = "it needs more than " + megabytes(s->maxBytes);
            TORCH_CHECK(false, "ltlens: the policy ", s->reason);
        }
        c10::DataPtr inner = m_base->allocate(n);
        if (inner.get() == nullptr || inner.get() != inner.get_context())
            return inner; // not a plain allocation: not counted
        void* data = inner.get();
        const c10::DeleterFnPtr deleter = inner.get_deleter();
        const c10::Device device = inner.device();
        inner.release_context();
        s->used += n;
        {
            const std::lock_guard<std::mutex> lock(allocationsMutex());
            allocations()[data] = Allocation{deleter, n, tCurrent};
        }
        return c10::DataPtr(data, data, &releaseCounted, device);
    }

    c10::DeleterFnPtr raw_deleter() const override { return &releaseCounted; }

private:
    c10::Allocator* m_base;
};

bool install()
{
    static const bool installed = [] {
        c10::Allocator* base = c10::GetCPUAllocator();
        static BudgetAllocator allocator(base);
        c10::SetCPUAllocator(&allocator, /*priority=*/100);
        return c10::GetCPUAllocator() == &allocator;
    }();
    return installed;
}

} // namespace

ForwardBudget::ForwardBudget(std::size_t maxBytes, double seconds)
    : m_state(std::make_shared<State>())
    , m_previous(tCurrent)
{
    install();
    m_state->maxBytes = maxBytes;
    m_state->seconds = seconds;
    m_state->hasDeadline = seconds > 0.0;
    m_state->deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(seconds > 0.0 ? seconds : 0.0));
    tCurrent = m_state;
}

ForwardBudget::~ForwardBudget()
{
    tCurrent = m_previous;
}

std::string ForwardBudget::reason() const
{
    return m_state->reason;
}

bool ForwardBudget::available()
{
    return install();
}

} // namespace ltlens::policy
