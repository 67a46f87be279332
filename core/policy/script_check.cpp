// The static check of a TorchScript policy's code. Kept free of C++20 like torchscript_policy.cpp
// (the fuzz build compiles LibTorch code as C++17).
#include "script_check.h"

#include <algorithm>
#include <cstring>
#include <string_view>

#include <torch/csrc/jit/passes/inliner.h>
#include <torch/script.h>

namespace ltlens::policy {

namespace {

// Sorted. Every entry is pure (touches no file, process, network or stream), deterministic (no
// random numbers, no uninitialised memory) and bounded by the sizes of its operands. In-place
// variants (a trailing '_') of an allowed name are allowed too.
const char* const kAllowed[] = {
    "aten::Bool",
    "aten::Float",
    "aten::FloatImplicit",
    "aten::Int",
    "aten::IntImplicit",
    "aten::ScalarImplicit",
    "aten::__and__",
    "aten::__contains__",
    "aten::__getitem__",
    "aten::__is__",
    "aten::__isnot__",
    "aten::__not__",
    "aten::__or__",
    "aten::__xor__",
    "aten::abs",
    "aten::acos",
    "aten::adaptive_avg_pool1d",
    "aten::adaptive_avg_pool2d",
    "aten::add",
    "aten::addmm",
    "aten::all",
    "aten::alpha_dropout",
    "aten::amax",
    "aten::amin",
    "aten::any",
    "aten::append",
    "aten::arange",
    "aten::argmax",
    "aten::argmin",
    "aten::asin",
    "aten::atan",
    "aten::atan2",
    "aten::avg_pool1d",
    "aten::avg_pool2d",
    "aten::baddbmm",
    "aten::batch_norm",
    "aten::bitwise_and",
    "aten::bitwise_not",
    "aten::bitwise_or",
    "aten::bitwise_xor",
    "aten::bmm",
    "aten::cat",
    "aten::ceil",
    "aten::celu",
    "aten::chunk",
    "aten::clamp",
    "aten::clamp_max",
    "aten::clamp_min",
    "aten::clip",
    "aten::clone",
    "aten::concat",
    "aten::contiguous",
    "aten::conv1d",
    "aten::conv2d",
    "aten::cos",
    "aten::cosh",
    "aten::cumsum",
    "aten::detach",
    "aten::dim",
    "aten::div",
    "aten::dot",
    "aten::dropout",
    "aten::einsum",
    "aten::elu",
    "aten::embedding",
    "aten::eq",
    "aten::erf",
    "aten::exp",
    "aten::expand",
    "aten::expand_as",
    "aten::expm1",
    "aten::feature_dropout",
    "aten::flatten",
    "aten::flip",
    "aten::floor",
    "aten::floor_divide",
    "aten::floordiv",
    "aten::fmod",
    "aten::format",
    "aten::full",
    "aten::full_like",
    "aten::gather",
    "aten::ge",
    "aten::gelu",
    "aten::glu",
    "aten::group_norm",
    "aten::gt",
    "aten::hardsigmoid",
    "aten::hardswish",
    "aten::hardtanh",
    "aten::index",
    "aten::index_select",
    "aten::instance_norm",
    "aten::layer_norm",
    "aten::le",
    "aten::leaky_relu",
    "aten::len",
    "aten::lerp",
    "aten::linear",
    "aten::list",
    "aten::log",
    "aten::log1p",
    "aten::log_sigmoid",
    "aten::log_softmax",
    "aten::logical_and",
    "aten::logical_not",
    "aten::logical_or",
    "aten::logical_xor",
    "aten::logsumexp",
    "aten::lt",
    "aten::masked_fill",
    "aten::matmul",
    "aten::max",
    "aten::max_pool1d",
    "aten::max_pool2d",
    "aten::maximum",
    "aten::mean",
    "aten::min",
    "aten::minimum",
    "aten::mish",
    "aten::mm",
    "aten::mul",
    "aten::mv",
    "aten::narrow",
    "aten::ne",
    "aten::neg",
    "aten::norm",
    "aten::numel",
    "aten::one_hot",
    "aten::ones",
    "aten::ones_like",
    "aten::permute",
    "aten::pow",
    "aten::prelu",
    "aten::prod",
    "aten::reciprocal",
    "aten::relu",
    "aten::relu6",
    "aten::remainder",
    "aten::repeat",
    "aten::reshape",
    "aten::reshape_as",
    "aten::round",
    "aten::rsqrt",
    "aten::rsub",
    "aten::scalar_tensor",
    "aten::select",
    "aten::selu",
    "aten::sigmoid",
    "aten::sign",
    "aten::silu",
    "aten::sin",
    "aten::sinh",
    "aten::size",
    "aten::slice",
    "aten::softmax",
    "aten::softplus",
    "aten::softsign",
    "aten::split",
    "aten::sqrt",
    "aten::square",
    "aten::squeeze",
    "aten::stack",
    "aten::std",
    "aten::str",
    "aten::sub",
    "aten::sum",
    "aten::t",
    "aten::tan",
    "aten::tanh",
    "aten::tensor",
    "aten::threshold",
    "aten::to",
    "aten::transpose",
    "aten::trunc",
    "aten::type_as",
    "aten::unbind",
    "aten::unflatten",
    "aten::unsqueeze",
    "aten::var",
    "aten::view",
    "aten::view_as",
    "aten::where",
    "aten::zero",
    "aten::zeros",
    "aten::zeros_like",
    "prim::Constant",
    "prim::DictConstruct",
    "prim::GetAttr",
    "prim::If",
    "prim::ListConstruct",
    "prim::ListUnpack",
    "prim::NumToTensor",
    "prim::RaiseException",
    "prim::TupleConstruct",
    "prim::TupleIndex",
    "prim::TupleUnpack",
    "prim::Uninitialized",
    "prim::abs",
    "prim::device",
    "prim::dtype",
    "prim::isinstance",
    "prim::max",
    "prim::min",
    "prim::shape",
    "prim::unchecked_cast",
};

// A bound on the work of one forward: operations after inlining. Real policies have tens to a
// few thousand.
constexpr int kMaxOperations = 20000;

bool allowed(std::string_view kind)
{
    const auto matches = [](std::string_view k) {
        return std::binary_search(std::begin(kAllowed), std::end(kAllowed), k,
                                  [](std::string_view a, std::string_view b) { return a < b; });
    };
    if (matches(kind))
        return true;
    // In-place variants mutate a tensor the policy owns; `copy_` and `fill_` are `copy`-free
    // forms of the same.
    if (kind.size() > 1 && kind.back() == '_' && kind.substr(kind.size() - 2) != "__")
        return matches(kind.substr(0, kind.size() - 1)) || kind == "aten::copy_" ||
               kind == "aten::fill_";
    return false;
}

std::optional<std::string> walk(const torch::jit::Block* block, int& operations)
{
    for (const torch::jit::Node* node : block->nodes()) {
        if (++operations > kMaxOperations)
            return "forward has more than " + std::to_string(kMaxOperations) + " operations";
        const std::string kind = node->kind().toQualString();
        if (!allowed(kind))
            return "forward uses " + kind + ", which is not among the operations a policy may use";
        for (const torch::jit::Block* inner : node->blocks())
            if (auto problem = walk(inner, operations))
                return problem;
    }
    return std::nullopt;
}

} // namespace

std::optional<std::string> forbiddenOperation(const torch::jit::Module& module)
{
    const auto method = module.find_method("forward");
    if (!method)
        return std::nullopt; // the caller reports the missing forward
    auto graph = method->graph()->copy();
    torch::jit::Inline(*graph);
    int operations = 0;
    return walk(graph->block(), operations);
}

const char* const* allowedOperations(int* count)
{
    *count = static_cast<int>(std::size(kAllowed));
    return kAllowed;
}

} // namespace ltlens::policy
