#include "protocol.h"

#include "store/run_json.h"
#include "util/errors.h"

#include <utility>
#include <vector>

namespace ltlens::cluster {

using nlohmann::json;

std::string encode(const json& j)
{
    const auto bytes = json::to_cbor(j);
    return {bytes.begin(), bytes.end()};
}

json decode(const std::string& bytes, const std::string& what)
{
    try {
        return json::from_cbor(bytes);
    } catch (const json::exception& e) {
        throw InputError(what + ": not a message of this program (" + e.what() + ")");
    }
}

namespace {

using Evaluation = search::CandidateEvaluation;

// The numbers results.json writes as null when they were not measured, or leaves out: here as
// they are, NaN included.
constexpr std::pair<const char*, double Evaluation::*> kNumbers[] = {
    {"wkl", &Evaluation::wkl},
    {"return", &Evaluation::expectedReturn},
    {"goal_probability", &Evaluation::goalProbability},
    {"trap_probability", &Evaluation::trapProbability},
    {"mean_length", &Evaluation::meanLength},
    {"target_satisfaction", &Evaluation::targetSatisfaction},
    {"uniform_satisfaction", &Evaluation::uniformSatisfaction},
    {"gap_value", &Evaluation::gap},
    {"gap_temperature_value", &Evaluation::gapTemperature},
};
// The learning curves, which results.json does not carry.
constexpr std::pair<const char*, std::vector<float> Evaluation::*> kCurves[] = {
    {"residuals", &Evaluation::residuals},
    {"curve_steps", &Evaluation::curveSteps},
    {"curve_returns", &Evaluation::curveReturns},
};

} // namespace

json evaluationToWire(const Evaluation& e, const std::vector<std::string>& names)
{
    json out = store::evaluationJson(e, names);
    for (const auto& [key, member] : kNumbers)
        out[key] = e.*member;
    for (const auto& [key, member] : kCurves)
        out[key] = e.*member;
    out["ranked_by_gap"] = e.rankedByGap;
    return out;
}

Evaluation evaluationFromWire(const json& j, const std::vector<std::string>& names)
{
    auto e = store::evaluationFromJson(j, names, "evaluation");
    for (const auto& [key, member] : kNumbers)
        e.*member = j.at(key).get<double>();
    for (const auto& [key, member] : kCurves)
        e.*member = j.at(key).get<std::vector<float>>();
    e.rankedByGap = j.at("ranked_by_gap").get<bool>();
    return e;
}

} // namespace ltlens::cluster
