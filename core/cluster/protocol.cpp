#include "protocol.h"

#include "store/run_json.h"
#include "util/errors.h"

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

json evaluationToWire(const search::CandidateEvaluation& e, const std::vector<std::string>& names)
{
    json out = store::evaluationJson(e, names);
    // Fields results.json leaves out, or writes as null.
    out["wkl"] = e.wkl;
    out["return"] = e.expectedReturn;
    out["goal_probability"] = e.goalProbability;
    out["trap_probability"] = e.trapProbability;
    out["mean_length"] = e.meanLength;
    out["target_satisfaction"] = e.targetSatisfaction;
    out["uniform_satisfaction"] = e.uniformSatisfaction;
    out["gap_value"] = e.gap;
    out["gap_temperature_value"] = e.gapTemperature;
    out["ranked_by_gap"] = e.rankedByGap;
    out["residuals"] = e.residuals;
    out["curve_steps"] = e.curveSteps;
    out["curve_returns"] = e.curveReturns;
    return out;
}

search::CandidateEvaluation evaluationFromWire(const json& j, const std::vector<std::string>& names)
{
    auto e = store::evaluationFromJson(j, names, "evaluation");
    const auto number = [&](const char* key) { return j.at(key).get<double>(); };
    e.wkl = number("wkl");
    e.expectedReturn = number("return");
    e.goalProbability = number("goal_probability");
    e.trapProbability = number("trap_probability");
    e.meanLength = number("mean_length");
    e.targetSatisfaction = number("target_satisfaction");
    e.uniformSatisfaction = number("uniform_satisfaction");
    e.gap = number("gap_value");
    e.gapTemperature = number("gap_temperature_value");
    e.rankedByGap = j.at("ranked_by_gap").get<bool>();
    e.residuals = j.at("residuals").get<std::vector<float>>();
    e.curveSteps = j.at("curve_steps").get<std::vector<float>>();
    e.curveReturns = j.at("curve_returns").get<std::vector<float>>();
    return e;
}

} // namespace ltlens::cluster
