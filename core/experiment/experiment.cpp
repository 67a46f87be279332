#include "experiment.h"

#include "env/python/python_environment.h"
#include "env/registry.h"
#include "exec/seeding.h"
#include "search/finite_setup.h"
#include "util/errors.h"
#include "util/input_file.h"
#include "util/sha256.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

namespace ltlens {

using nlohmann::json;

namespace {

std::string keepReplicateName(LearnerConfig::KeepReplicate k)
{
    switch (k) {
    case LearnerConfig::KeepReplicate::BestReturn:
        return "best-return";
    case LearnerConfig::KeepReplicate::BestUtility:
        return "best-utility";
    case LearnerConfig::KeepReplicate::MostEntropic:
        break;
    }
    return "most-entropic";
}

std::string typeName(const json& v)
{
    if (v.is_boolean())
        return "a boolean";
    if (v.is_number_integer() || v.is_number_unsigned())
        return "an integer";
    if (v.is_number())
        return "a number";
    if (v.is_string())
        return "a string";
    if (v.is_array())
        return "an array";
    if (v.is_object())
        return "an object";
    return "null";
}

// Reads one JSON object, remembering which fields were consumed so that the rest can be
// reported as unknown.
class ObjectReader {
public:
    ObjectReader(const json& object, std::string path, std::string file)
        : m_object(object)
        , m_path(std::move(path))
        , m_file(std::move(file))
    {
        if (!object.is_object())
            fail("expected an object, got " + typeName(object));
    }

    [[noreturn]] void fail(const std::string& message, const std::string& field = {}) const
    {
        const std::string where = field.empty() ? m_path : qualified(field);
        throw InputError(m_file + ": " + (where.empty() ? "" : where + ": ") + message);
    }

    std::string qualified(const std::string& field) const
    {
        return m_path.empty() ? field : m_path + "." + field;
    }

    const json* find(const std::string& field)
    {
        m_seen.insert(field);
        auto it = m_object.find(field);
        return it == m_object.end() ? nullptr : &*it;
    }

    bool has(const std::string& field) const { return m_object.contains(field); }

    std::string string(const std::string& field, const std::string& fallback)
    {
        const json* v = find(field);
        if (!v)
            return fallback;
        if (!v->is_string())
            fail("expected a string, got " + typeName(*v), field);
        return v->get<std::string>();
    }

    std::string requiredString(const std::string& field)
    {
        if (!has(field))
            fail("missing required field", field);
        return string(field, {});
    }

    double number(const std::string& field, double fallback)
    {
        const json* v = find(field);
        if (!v)
            return fallback;
        if (!v->is_number())
            fail("expected a number, got " + typeName(*v), field);
        return v->get<double>();
    }

    std::int64_t integer(const std::string& field, std::int64_t fallback)
    {
        const json* v = find(field);
        if (!v)
            return fallback;
        if (!v->is_number_integer() && !v->is_number_unsigned())
            fail("expected an integer, got " + typeName(*v), field);
        if (v->is_number_unsigned() && v->get<std::uint64_t>() > std::uint64_t(INT64_MAX))
            fail("the integer is too large", field);
        return v->get<std::int64_t>();
    }

    // An int-sized field, checked before the narrowing, so that 2^32 + 1 is not read as 1.
    int smallInteger(const std::string& field, int fallback)
    {
        const std::int64_t v = integer(field, fallback);
        if (v < INT32_MIN || v > INT32_MAX)
            fail("the integer " + std::to_string(v) + " is too large", field);
        return static_cast<int>(v);
    }

    bool boolean(const std::string& field, bool fallback)
    {
        const json* v = find(field);
        if (!v)
            return fallback;
        if (!v->is_boolean())
            fail("expected true or false, got " + typeName(*v), field);
        return v->get<bool>();
    }

    void requireRange(const std::string& field, double value, double lo, double hi,
                      bool loOpen = false, bool hiOpen = false)
    {
        const bool ok = (loOpen ? value > lo : value >= lo) && (hiOpen ? value < hi : value <= hi);
        if (!ok) {
            std::ostringstream msg;
            msg << "value " << value << " is outside " << (loOpen ? "(" : "[") << lo << ", " << hi
                << (hiOpen ? ")" : "]");
            fail(msg.str(), field);
        }
    }

    void rejectUnknown() const
    {
        for (auto it = m_object.begin(); it != m_object.end(); ++it)
            if (!m_seen.count(it.key()))
                fail("unknown field (check the spelling; see docs/experiment.md)", it.key());
    }

    const std::string& file() const { return m_file; }

private:
    const json& m_object;
    std::string m_path;
    std::string m_file;
    std::set<std::string> m_seen;
};

std::vector<int> readLayers(ObjectReader& r, const std::string& field, std::vector<int> fallback)
{
    const json* v = r.find(field);
    if (!v)
        return fallback;
    if (!v->is_array() || v->empty())
        r.fail("expected a non-empty array of layer sizes, e.g. [64, 64]", field);
    std::vector<int> out;
    for (const auto& x : *v) {
        if (!x.is_number_integer() || x.get<std::int64_t>() < 1 || x.get<std::int64_t>() > 4096)
            r.fail("layer sizes must be integers in [1, 4096]", field);
        out.push_back(x.get<int>());
    }
    return out;
}

learn::PpoConfig readPpo(const json& object, const std::string& path, const std::string& file,
                         learn::PpoConfig c)
{
    ObjectReader r(object, path, file);
    c.steps = r.integer("steps", c.steps);
    r.requireRange("steps", static_cast<double>(c.steps), 1, 1e10);
    c.envs = r.smallInteger("envs", c.envs);
    r.requireRange("envs", c.envs, 1, 1024);
    c.rolloutSteps = r.smallInteger("rollout_steps", c.rolloutSteps);
    r.requireRange("rollout_steps", c.rolloutSteps, 1, 100000);
    c.minibatch = r.smallInteger("minibatch", c.minibatch);
    r.requireRange("minibatch", c.minibatch, 1, 10'000'000);
    c.epochs = r.smallInteger("epochs", c.epochs);
    r.requireRange("epochs", c.epochs, 1, 1000);
    c.learningRate = r.number("learning_rate", c.learningRate);
    r.requireRange("learning_rate", c.learningRate, 0.0, 1.0, true);
    c.clip = r.number("clip", c.clip);
    r.requireRange("clip", c.clip, 0.0, 1.0, true);
    c.gaeLambda = r.number("gae_lambda", c.gaeLambda);
    r.requireRange("gae_lambda", c.gaeLambda, 0.0, 1.0);
    c.entropyCoef = r.number("entropy_coef", c.entropyCoef);
    r.requireRange("entropy_coef", c.entropyCoef, 0.0, 100.0);
    c.valueCoef = r.number("value_coef", c.valueCoef);
    r.requireRange("value_coef", c.valueCoef, 0.0, 100.0);
    c.maxGradNorm = r.number("max_grad_norm", c.maxGradNorm);
    r.requireRange("max_grad_norm", c.maxGradNorm, 0.0, 1e6, true);
    c.hidden = readLayers(r, "hidden", c.hidden);
    c.activation = r.string("activation", c.activation);
    if (c.activation != "tanh" && c.activation != "relu")
        r.fail("unknown activation '" + c.activation + "' (known: tanh, relu)", "activation");
    c.logStdInit = r.number("log_std_init", c.logStdInit);
    r.requireRange("log_std_init", c.logStdInit, -20.0, 2.0);
    c.stateDependentStd = r.boolean("state_dependent_std", c.stateDependentStd);
    c.normalizeObservations = r.boolean("normalize_observations", c.normalizeObservations);
    c.normalizeAdvantages = r.boolean("normalize_advantages", c.normalizeAdvantages);
    c.features = r.string("features", c.features);
    if (c.features != "observation" && c.features != "cells")
        r.fail("unknown input features '" + c.features + "' (known: observation, cells)",
               "features");
    c.replicates = r.smallInteger("replicates", c.replicates);
    r.requireRange("replicates", c.replicates, 1, 100);
    r.rejectUnknown();
    return c;
}

learn::SacConfig readSac(const json& object, const std::string& path, const std::string& file,
                         learn::SacConfig c)
{
    ObjectReader r(object, path, file);
    c.steps = r.integer("steps", c.steps);
    r.requireRange("steps", static_cast<double>(c.steps), 1, 1e10);
    c.bufferSize = r.integer("buffer_size", c.bufferSize);
    r.requireRange("buffer_size", static_cast<double>(c.bufferSize), 1, 1e8);
    c.batch = r.smallInteger("batch", c.batch);
    r.requireRange("batch", c.batch, 1, 1'000'000);
    c.learningStarts = r.smallInteger("learning_starts", c.learningStarts);
    r.requireRange("learning_starts", c.learningStarts, 0, 100'000'000);
    c.learningRate = r.number("learning_rate", c.learningRate);
    r.requireRange("learning_rate", c.learningRate, 0.0, 1.0, true);
    c.tau = r.number("tau", c.tau);
    r.requireRange("tau", c.tau, 0.0, 1.0, true);
    c.trainFrequency = r.smallInteger("train_frequency", c.trainFrequency);
    r.requireRange("train_frequency", c.trainFrequency, 1, 1'000'000);
    c.gradientSteps = r.smallInteger("gradient_steps", c.gradientSteps);
    r.requireRange("gradient_steps", c.gradientSteps, 0, 1000);
    c.hidden = readLayers(r, "hidden", c.hidden);
    c.her = r.boolean("her", c.her);
    c.herSampledGoals = r.smallInteger("her_sampled_goals", c.herSampledGoals);
    r.requireRange("her_sampled_goals", c.herSampledGoals, 1, 100);
    c.initialAlpha = r.number("initial_alpha", c.initialAlpha);
    r.requireRange("initial_alpha", c.initialAlpha, 0.0, 1e6, true);
    c.replicates = r.smallInteger("replicates", c.replicates);
    r.requireRange("replicates", c.replicates, 1, 100);
    r.rejectUnknown();
    return c;
}

LearnerConfig readLearner(const json& object, const std::string& path, const std::string& file,
                          const LearnerConfig& defaults)
{
    ObjectReader r(object, path, file);
    LearnerConfig c = defaults;
    c.type = r.string("type", c.type);
    if (c.type != "soft-vi" && c.type != "ppo" && c.type != "sac")
        r.fail("unknown learner '" + c.type + "' (known: soft-vi, ppo, sac)", "type");
    c.calibrateTemperature = r.boolean("calibrate_temperature", c.calibrateTemperature);
    c.warmStart = r.boolean("warm_start", c.warmStart);
    c.shareTwins = r.boolean("share_twins", c.shareTwins);
    const std::string kernels =
        r.string("kernels", c.kernels == learn::Kernels::Scalar ? "scalar" : "vectorised");
    if (kernels == "vectorised")
        c.kernels = learn::Kernels::Vectorised;
    else if (kernels == "scalar")
        c.kernels = learn::Kernels::Scalar;
    else
        r.fail("unknown choice '" + kernels + "' (known: vectorised, scalar)", "kernels");
    const std::string keep = r.string("keep_replicate", keepReplicateName(c.keepReplicate));
    if (keep == "most-entropic")
        c.keepReplicate = LearnerConfig::KeepReplicate::MostEntropic;
    else if (keep == "best-return")
        c.keepReplicate = LearnerConfig::KeepReplicate::BestReturn;
    else if (keep == "best-utility")
        c.keepReplicate = LearnerConfig::KeepReplicate::BestUtility;
    else
        r.fail("unknown choice '" + keep + "' (known: most-entropic, best-return, best-utility)",
               "keep_replicate");
    c.maxReplicates = r.smallInteger("max_replicates", c.maxReplicates);
    r.requireRange("max_replicates", c.maxReplicates, 1, 100);
    const std::string seeds = r.string(
        "candidate_seeds",
        c.candidateSeeds == LearnerConfig::CandidateSeeds::Shared ? "shared" : "per-formula");
    if (seeds == "per-formula")
        c.candidateSeeds = LearnerConfig::CandidateSeeds::PerFormula;
    else if (seeds == "shared")
        c.candidateSeeds = LearnerConfig::CandidateSeeds::Shared;
    else
        r.fail("unknown choice '" + seeds + "' (known: per-formula, shared)", "candidate_seeds");
    if (const json* v = r.find("ppo"))
        c.ppo = readPpo(*v, r.qualified("ppo"), file, c.ppo);
    if (const json* v = r.find("sac"))
        c.sac = readSac(*v, r.qualified("sac"), file, c.sac);
    const std::int64_t seed = r.integer("seed", static_cast<std::int64_t>(c.seed));
    r.requireRange("seed", static_cast<double>(seed), 0, 9.0e18);
    c.seed = static_cast<std::uint64_t>(seed);
    c.gamma = r.number("gamma", c.gamma);
    r.requireRange("gamma", c.gamma, 0.0, 1.0, false, true);
    c.temperature = r.number("temperature", c.temperature);
    r.requireRange("temperature", c.temperature, 0.0, 1e6, true);
    c.tolerance = r.number("tolerance", c.tolerance);
    r.requireRange("tolerance", c.tolerance, 0.0, 1.0, true);
    c.maxSweeps = r.smallInteger("max_sweeps", c.maxSweeps);
    r.requireRange("max_sweeps", c.maxSweeps, 1, 10'000'000);
    c.andersonMemory = r.smallInteger("anderson_memory", c.andersonMemory);
    r.requireRange("anderson_memory", c.andersonMemory, 0, 20);
    r.rejectUnknown();
    return c;
}

logic::Predicate readPredicate(const json& object, const std::string& path, const std::string& file,
                               const std::vector<logic::Predicate>& earlier)
{
    ObjectReader r(object, path, file);
    logic::Predicate p;
    p.name = r.requiredString("name");
    if (!logic::isValidPredicateName(p.name))
        r.fail("'" + p.name +
                   "' is not an identifier (letters, digits, '_'; not F, G, and, or, not)",
               "name");
    for (const auto& q : earlier)
        if (q.name == p.name)
            r.fail("predicate '" + p.name + "' is defined twice", "name");
    p.feature = r.requiredString("feature");
    if (!r.has("threshold"))
        r.fail("missing required field", "threshold");
    p.threshold = r.number("threshold", 0.0);
    const std::string comparison = r.string("comparison", "<");
    const auto parsed = logic::comparisonFromString(comparison);
    if (!parsed)
        r.fail("unknown comparison '" + comparison + "' (known: <, >)", "comparison");
    p.comparison = *parsed;
    p.description = r.string("description", "");
    r.rejectUnknown();
    return p;
}

std::filesystem::path resolvePath(const std::filesystem::path& file, const std::string& value)
{
    std::filesystem::path p(value);
    if (p.is_relative() && !file.empty())
        p = file.parent_path() / p;
    return p.lexically_normal();
}

void applyOverride(json& root, const std::string& setting, const std::string& file)
{
    const auto eq = setting.find('=');
    if (eq == std::string::npos || eq == 0)
        throw InputError(file + ": --set '" + setting + "': expected key.path=value");
    const std::string path = setting.substr(0, eq);
    const std::string text = setting.substr(eq + 1);
    json value;
    try {
        value = json::parse(text);
    } catch (const json::parse_error&) {
        value = text; // a bare word is a string
    } catch (const json::out_of_range&) {
        throw InputError(file + ": --set '" + setting + "': the number is too large");
    }
    json* node = &root;
    std::string rest = path;
    while (true) {
        const auto dot = rest.find('.');
        const std::string key = rest.substr(0, dot);
        if (key.empty())
            throw InputError(file + ": --set '" + setting + "': empty key in '" + path + "'");
        if (!node->is_object())
            throw InputError(file + ": --set '" + setting + "': '" + key +
                             "' is not inside an object");
        if (dot == std::string::npos) {
            (*node)[key] = value;
            return;
        }
        node = &(*node)[key];
        if (node->is_null())
            *node = json::object();
        rest = rest.substr(dot + 1);
    }
}

} // namespace

std::uint64_t LearnerConfig::candidateSeed(const std::string& spec, const std::string& job) const
{
    // Shared seeds keep the per-job suffix, so that replicates still differ from each other.
    const std::string scope = candidateSeeds == CandidateSeeds::Shared ? "candidate" : spec;
    return exec::deriveSeed(seed, scope + "#" + job);
}

std::string toString(KlDirection d)
{
    return d == KlDirection::CandidateTarget ? "candidate||target" : "target||candidate";
}

std::string toString(ScoreKind s)
{
    return s == ScoreKind::Wkl ? "wkl" : "optimality-gap";
}

std::string toString(EvaluationStates s)
{
    switch (s) {
    case EvaluationStates::All:
        return "all";
    case EvaluationStates::CandidateNonTrap:
        return "candidate-non-trap";
    case EvaluationStates::BothNonTrap:
        return "both-non-trap";
    case EvaluationStates::TargetVisits:
        return "target-visits";
    }
    return "all";
}

const search::ExactHooks* EnvironmentConfig::exactHooks() const
{
    if (builtin && builtin->exact)
        return builtin->exact;
    return finite ? &search::finiteModelHooks() : nullptr;
}

std::string toString(SearchStrategy s)
{
    switch (s) {
    case SearchStrategy::Paper:
        return "paper";
    case SearchStrategy::Exhaustive:
        return "exhaustive";
    case SearchStrategy::Racing:
        return "racing";
    case SearchStrategy::Auto:
        break;
    }
    return "auto";
}

std::string toString(StartDistribution s)
{
    return s == StartDistribution::Classes ? "classes" : "bit-vectors";
}

namespace {

// The settings of the environment: the object "settings", or for a built-in with inline
// settings the fields of "environment" itself. File settings are resolved against the
// experiment's folder.
json readSettings(ObjectReader& r, const std::filesystem::path& file,
                  const env::RegisteredType* builtin)
{
    json settings = json::object();
    if (builtin && !builtin->inlineSettings.empty()) {
        if (r.find("settings")) {
            std::string names;
            for (const auto& name : builtin->inlineSettings)
                names += (names.empty() ? "" : ", ") + name;
            r.fail(builtin->name + " takes its settings as fields of \"environment\" itself (" +
                       names + ")",
                   "settings");
        }
        for (const auto& name : builtin->inlineSettings)
            if (const json* v = r.find(name))
                settings[name] = *v;
    } else if (const json* given = r.find("settings")) {
        if (!given->is_object())
            r.fail("expected an object, got " + typeName(*given), "settings");
        settings = *given;
    }
    if (builtin)
        for (const auto& name : builtin->fileSettings) {
            const auto it = settings.find(name);
            if (it != settings.end() && it->is_string())
                *it = resolvePath(file, it->get<std::string>()).string();
        }
    return settings;
}

// Where the environment's own message about its settings is reported: an inline setting's
// message ("max_steps: ...") names its field of "environment"; others name "settings".
[[noreturn]] void failSettings(ObjectReader& r, const env::EnvironmentType& type,
                               const env::RegisteredType* builtin, const std::string& message)
{
    if (builtin)
        for (const auto& name : builtin->inlineSettings)
            if (message.rfind(name + ": ", 0) == 0)
                r.fail(message.substr(name.size() + 2), name);
    r.fail(type.name + ": " + message, "settings");
}

// A built-in's settings at their defaults; empty when it has a required setting (a file).
std::string defaultSettingsOf(const env::EnvironmentType& type)
{
    try {
        return type.create(json::object())->settings().dump();
    } catch (const env::SettingsError&) {
        return {};
    }
}

// The environment, made by its own factory from its settings, which it may reject with its own
// message.
void createEnvironment(ObjectReader& r, const env::EnvironmentType& type,
                       const std::filesystem::path& file, EnvironmentConfig& e)
{
    const json settings = readSettings(r, file, e.builtin);
    try {
        e.simulator = type.create(settings);
        if (!e.simulator)
            throw env::SettingsError("the environment's create function returned nothing");
        e.settingsJson = e.simulator->settings().dump();
        // Inline settings (capture-the-flag's) are always written; others only when they
        // differ from the defaults.
        if (e.builtin && e.builtin->inlineSettings.empty())
            e.defaultSettingsJson = defaultSettingsOf(type);
        e.maxSteps = e.simulator->maxSteps();
        if (!(e.builtin && e.builtin->exact))
            e.finite = e.simulator->finiteModel();
    } catch (const InputError&) {
        throw;
    } catch (const std::exception& err) {
        failSettings(r, type, e.builtin, err.what());
    }
    if (e.maxSteps < 1)
        r.fail(type.name + ": the time limit must be at least 1 step, not " +
                   std::to_string(e.maxSteps),
               "settings");
}

// A Python class (docs/environments/python.md): its module is imported in a host process now, so
// that every mistake in it is reported while the experiment is read.
void readPythonEnvironment(ObjectReader& r, const std::filesystem::path& file,
                           const std::string& fileName, EnvironmentConfig& e)
{
    env::python::PythonConfig config;
    json fields = json::object();
    config.module = r.requiredString("module");
    config.className = r.requiredString("class");
    fields["module"] = config.module;
    fields["class"] = config.className;
    const std::filesystem::path folder =
        file.parent_path().empty() ? std::filesystem::path(".") : file.parent_path();
    if (r.has("path")) {
        const std::string given = r.string("path", "");
        const auto path = resolvePath(file, given);
        std::error_code ec;
        if (!std::filesystem::is_directory(path, ec))
            r.fail("no folder " + path.string(), "path");
        config.pythonPath.push_back(std::filesystem::absolute(path));
        fields["path"] = given;
    }
    if (const json* extra = r.find("python_path")) {
        if (!extra->is_array())
            r.fail("expected an array of folders, got " + typeName(*extra), "python_path");
        for (const auto& p : *extra) {
            if (!p.is_string())
                r.fail("expected folder names, got " + typeName(p), "python_path");
            config.pythonPath.push_back(
                std::filesystem::absolute(resolvePath(file, p.get<std::string>())));
        }
        fields["python_path"] = *extra;
    }
    config.pythonPath.push_back(std::filesystem::absolute(folder));
    if (r.has("features")) {
        config.features = r.string("features", "");
        fields["features"] = config.features;
    }
    if (r.has("max_steps")) {
        config.maxSteps = r.smallInteger("max_steps", 0);
        if (config.maxSteps < 1)
            r.fail("must be at least 1", "max_steps");
        fields["max_steps"] = config.maxSteps;
    }
    config.settings = readSettings(r, file, nullptr);
    env::python::PythonEnvironmentInfo info;
    try {
        e.simulator = env::python::createPythonEnvironment(config, info);
    } catch (const UserCodeError& err) {
        throw UserCodeError(fileName + ": " + r.qualified("module") + ": " + err.what(),
                            err.details());
    } catch (const InputError& err) {
        r.fail(err.what(), "module");
    }
    e.settingsJson = e.simulator->settings().dump();
    e.maxSteps = e.simulator->maxSteps();
    e.pythonFieldsJson = fields.dump();
    e.pluginName = info.name;
    // Keyed by what the code is: a changed module never answers from the old one's evaluations.
    std::string hashes = config.module + "." + config.className + "\n" + config.features + "\n";
    for (const auto& source : info.sources) {
        hashes += sha256OfFile(source) + "\n";
        if (e.plugin.empty())
            e.plugin = source;
    }
    if (e.plugin.empty())
        e.plugin = config.module;
    e.pluginHash = sha256Hex(hashes);
}

void readEnvironment(ObjectReader& r, const std::filesystem::path& file,
                     const std::string& fileName, EnvironmentConfig& e)
{
    e.type = r.string("type", env::builtinEnvironments().front().name);
    const env::EnvironmentType* type = nullptr;
    if (e.type == env::python::kPythonType) {
        readPythonEnvironment(r, file, fileName, e);
        return;
    }
    if (e.type == env::kPluginType) {
        e.pluginGiven = r.requiredString("plugin");
        e.plugin = env::resolvePlugin(e.pluginGiven, file, fileName + ": " + r.qualified("plugin"));
        const env::LoadedPlugin& loaded = env::loadPlugin(e.plugin);
        e.pluginHash = loaded.contentHash;
        e.pluginName = loaded.type->name;
        type = loaded.type;
    } else if (const auto* builtin = env::findBuiltin(e.type)) {
        e.builtin = builtin;
        type = builtin->type;
    } else {
        r.fail("unknown environment type '" + e.type + "' (known: " + env::builtinNames() + ", " +
                   env::kPluginType + ", " + env::python::kPythonType + ")",
               "type");
    }
    createEnvironment(r, *type, file, e);
}

// Every predicate's feature must be one the environment measures.
void requireFeatures(const Experiment& ex, ObjectReader& top)
{
    std::vector<std::string> names;
    for (const auto& f : ex.environment.simulator->features())
        names.push_back(f.name);
    for (int k = 0; k < ex.predicates.size(); ++k) {
        const auto& p = ex.predicates[k];
        if (std::find(names.begin(), names.end(), p.feature) != names.end())
            continue;
        std::string known;
        for (const auto& n : names)
            known += (known.empty() ? "" : ", ") + n;
        top.fail("unknown feature '" + p.feature + "' for " + ex.environment.name() +
                     " (known: " + known + ")",
                 "predicates[" + std::to_string(k) + "].feature");
    }
}

// evaluation.score and evaluation.gap_temperature ("fit" or a temperature).
void readScore(ObjectReader& r, Experiment& ex)
{
    const std::string score = r.string("score", toString(ex.evaluation.score));
    if (score == "wkl")
        ex.evaluation.score = ScoreKind::Wkl;
    else if (score == "optimality-gap")
        ex.evaluation.score = ScoreKind::OptimalityGap;
    else
        r.fail("unknown score '" + score + "' (known: wkl, optimality-gap)", "score");
    // On a simulator the target's Q-values are estimated by branching from its sampled states
    // (docs/method.md): how many states, atoms per state, branches per atom and independent
    // replicates.
    ex.evaluation.gapStates = r.smallInteger("gap_states", ex.evaluation.gapStates);
    r.requireRange("gap_states", ex.evaluation.gapStates, 1, 100'000);
    ex.evaluation.gapActions = r.smallInteger("gap_actions", ex.evaluation.gapActions);
    r.requireRange("gap_actions", ex.evaluation.gapActions, 2, 1024);
    ex.evaluation.gapRollouts = r.smallInteger("gap_rollouts", ex.evaluation.gapRollouts);
    r.requireRange("gap_rollouts", ex.evaluation.gapRollouts, 1, 1000);
    ex.evaluation.gapReplicates = r.smallInteger("gap_replicates", ex.evaluation.gapReplicates);
    r.requireRange("gap_replicates", ex.evaluation.gapReplicates, 1, 100);
    if (const json* t = r.find("gap_temperature")) {
        if (t->is_string() && t->get<std::string>() == "fit")
            ex.evaluation.gapTemperature = 0.0;
        else if (t->is_number() && t->get<double>() > 0.0 && std::isfinite(t->get<double>()))
            ex.evaluation.gapTemperature = t->get<double>();
        else
            r.fail("expected \"fit\" or a temperature above 0, got " + t->dump(),
                   "gap_temperature");
    }
}

// search.racing_rounds: "auto" (stored as 0) or a number of halving rounds.
void readRacingRounds(ObjectReader& r, SearchConfig& c)
{
    const json* rounds = r.find("racing_rounds");
    if (rounds && rounds->is_string() && rounds->get<std::string>() == "auto") {
        c.racingRounds = 0;
        return;
    }
    if (rounds && !rounds->is_number_integer())
        r.fail("expected \"auto\" or a number of rounds from 1 to 10, got " + rounds->dump(),
               "racing_rounds");
    c.racingRounds = r.smallInteger("racing_rounds", c.racingRounds);
    if (rounds)
        r.requireRange("racing_rounds", c.racingRounds, 1, 10);
}

} // namespace

Experiment parseExperiment(const std::string& text, const std::filesystem::path& file,
                           const std::vector<std::string>& overrides)
{
    const std::string fileName = file.empty() ? std::string("<experiment>") : file.string();
    json root;
    try {
        root = json::parse(text);
    } catch (const json::out_of_range& e) {
        // A number beyond double's range (found by tests/fuzz/fuzz_experiment).
        throw InputError(fileName +
                         ": invalid JSON (a number is too large: " + std::string(e.what()) + ")");
    } catch (const json::parse_error& e) {
        // nlohmann reports a byte offset; turn it into line and column.
        const size_t offset = std::min(e.byte, text.size());
        size_t line = 1, column = 1;
        for (size_t k = 0; k + 1 < offset; ++k) {
            if (text[k] == '\n') {
                ++line;
                column = 1;
            } else {
                ++column;
            }
        }
        std::string what = e.what();
        const auto pos = what.find("parse error");
        throw InputError(fileName + ":" + std::to_string(line) + ":" + std::to_string(column) +
                         ": invalid JSON (" + (pos == std::string::npos ? what : what.substr(pos)) +
                         ")");
    }
    for (const auto& o : overrides)
        applyOverride(root, o, fileName);

    Experiment ex;
    ex.file = file;
    ObjectReader top(root, "", fileName);
    ex.name = top.string("name", ex.name);

    if (const json* env = top.find("environment")) {
        ObjectReader r(*env, "environment", fileName);
        readEnvironment(r, file, fileName, ex.environment);
        r.rejectUnknown();
    } else {
        top.fail("missing required field", "environment");
    }

    if (const json* preds = top.find("predicates")) {
        if (!preds->is_array())
            top.fail("expected an array, got " + typeName(*preds), "predicates");
        std::vector<logic::Predicate> list;
        for (size_t k = 0; k < preds->size(); ++k) {
            const std::string path = "predicates[" + std::to_string(k) + "]";
            list.push_back(readPredicate((*preds)[k], path, fileName, list));
        }
        if (list.size() < 2)
            top.fail("at least 2 predicates are needed (one for each part), got " +
                         std::to_string(list.size()),
                     "predicates");
        if (list.size() > static_cast<size_t>(logic::kMaxPredicates))
            top.fail("at most " + std::to_string(logic::kMaxPredicates) +
                         " predicates are supported, got " + std::to_string(list.size()),
                     "predicates");
        ex.predicates = logic::PredicateSet(std::move(list));
    } else {
        top.fail("missing required field", "predicates");
    }
    requireFeatures(ex, top);

    // Input features belong to one environment's observation.
    auto requireFeaturesFit = [&](const LearnerConfig& l, const std::string& path) {
        if (l.ppo.features == "observation")
            return;
        const auto* builtin = ex.environment.builtin;
        const auto& own = builtin ? builtin->inputFeatures : std::vector<std::string>{};
        if (std::find(own.begin(), own.end(), l.ppo.features) != own.end())
            return;
        std::string known = "observation";
        for (const auto& f : own)
            known += ", " + f;
        top.fail(ex.environment.name() + " has no input features '" + l.ppo.features +
                     "' (known: " + known + ")",
                 path + ".ppo.features");
    };
    if (const json* l = top.find("learner")) {
        ex.learner = readLearner(*l, "learner", fileName, ex.learner);
        requireFeaturesFit(ex.learner, "learner");
    }

    if (const json* t = top.find("target")) {
        ObjectReader r(*t, "target", fileName);
        if (r.has("policy"))
            ex.target.policy = resolvePath(file, r.string("policy", ""));
        if (r.has("spec"))
            ex.target.spec = r.string("spec", "");
        if (const json* l = r.find("learner")) {
            ex.target.learner = readLearner(*l, "target.learner", fileName, ex.learner);
            requireFeaturesFit(*ex.target.learner, "target.learner");
        }
        if (ex.target.policy && ex.target.spec)
            r.fail("give either 'policy' or 'spec', not both");
        r.rejectUnknown();
    }

    if (const json* rw = top.find("reward")) {
        ObjectReader r(*rw, "reward", fileName);
        const std::string kind = r.string("kind", automaton::toString(ex.reward.kind));
        try {
            ex.reward.kind = automaton::rewardKindFromString(kind);
        } catch (const InputError& e) {
            r.fail(e.what(), "kind");
        }
        ex.reward.scale = r.number("scale", ex.reward.scale);
        r.requireRange("scale", ex.reward.scale, 0.0, 1e9, true);
        ex.reward.beta = r.number("beta", ex.reward.beta);
        r.requireRange("beta", ex.reward.beta, 0.0, 1.0, false, true);
        ex.reward.trapPenalty = r.number("trap_penalty", ex.reward.trapPenalty);
        r.requireRange("trap_penalty", ex.reward.trapPenalty, 0.0, 1e9);
        ex.reward.endPenalty = r.number("end_penalty", ex.reward.endPenalty);
        r.requireRange("end_penalty", ex.reward.endPenalty, 0.0, 1e9);
        // An exact product values the environment's end of an episode as the end of the game,
        // not as a reward; an end penalty there would need its Bellman operator changed.
        if (ex.reward.endPenalty != 0.0 && ex.environment.exact())
            r.fail("simulator environments only, not " + ex.environment.name() + "'s exact model",
                   "end_penalty");
        r.rejectUnknown();
    }

    if (const json* ev = top.find("evaluation")) {
        ObjectReader r(*ev, "evaluation", fileName);
        const std::string kl = r.string("kl", toString(ex.evaluation.kl));
        if (kl == "candidate||target")
            ex.evaluation.kl = KlDirection::CandidateTarget;
        else if (kl == "target||candidate")
            ex.evaluation.kl = KlDirection::TargetCandidate;
        else
            r.fail("unknown KL direction '" + kl +
                       "' (known: candidate||target, target||candidate)",
                   "kl");
        ex.evaluation.weighted = r.boolean("weighted", ex.evaluation.weighted);
        const std::string states = r.string("states", toString(ex.evaluation.states));
        if (states == "all")
            ex.evaluation.states = EvaluationStates::All;
        else if (states == "candidate-non-trap")
            ex.evaluation.states = EvaluationStates::CandidateNonTrap;
        else if (states == "both-non-trap")
            ex.evaluation.states = EvaluationStates::BothNonTrap;
        else if (states == "target-visits")
            ex.evaluation.states = EvaluationStates::TargetVisits;
        else
            r.fail("unknown state set '" + states +
                       "' (known: all, candidate-non-trap, both-non-trap, target-visits)",
                   "states");
        const std::string continuous =
            r.string("continuous_kl", ex.evaluation.clippedKl ? "clipped" : "pre-clip");
        if (continuous != "clipped" && continuous != "pre-clip")
            r.fail("unknown continuous KL '" + continuous + "' (known: clipped, pre-clip)",
                   "continuous_kl");
        ex.evaluation.clippedKl = continuous == "clipped";
        ex.evaluation.samples = r.smallInteger("samples", ex.evaluation.samples);
        r.requireRange("samples", ex.evaluation.samples, 1, 1'000'000);
        ex.evaluation.episodes = r.smallInteger("episodes", ex.evaluation.episodes);
        r.requireRange("episodes", ex.evaluation.episodes, 1, 10'000'000);
        ex.evaluation.returnThreshold = r.number("return_threshold", ex.evaluation.returnThreshold);
        ex.evaluation.nearTieTolerance =
            r.number("near_tie_tolerance", ex.evaluation.nearTieTolerance);
        r.requireRange("near_tie_tolerance", ex.evaluation.nearTieTolerance, 0.0, 10.0);
        ex.evaluation.fidelity = r.boolean("fidelity", ex.evaluation.fidelity);
        readScore(r, ex);
        r.rejectUnknown();
    }

    if (const json* s = top.find("search")) {
        ObjectReader r(*s, "search", fileName);
        auto& c = ex.search;
        const std::string strategy = r.string("strategy", toString(c.strategy));
        if (strategy == "paper")
            c.strategy = SearchStrategy::Paper;
        else if (strategy == "exhaustive")
            c.strategy = SearchStrategy::Exhaustive;
        else if (strategy == "auto")
            c.strategy = SearchStrategy::Auto;
        else if (strategy == "racing")
            c.strategy = SearchStrategy::Racing;
        else
            r.fail("unknown strategy '" + strategy + "' (known: paper, exhaustive, auto, racing)",
                   "strategy");
        if (c.strategy == SearchStrategy::Racing && ex.evaluation.score == ScoreKind::OptimalityGap)
            r.fail("racing trains candidates, and evaluation.score = optimality-gap trains none "
                   "(use exhaustive or auto)",
                   "strategy");
        c.budgetSeconds = r.number("budget_seconds", c.budgetSeconds);
        if (!(c.budgetSeconds > 0.0) || !std::isfinite(c.budgetSeconds))
            r.fail("must be a positive number of seconds, got " + std::to_string(c.budgetSeconds),
                   "budget_seconds");
        c.confirmations = r.smallInteger("confirmations", c.confirmations);
        r.requireRange("confirmations", c.confirmations, 1, 1000);
        readRacingRounds(r, c);
        c.semifinalReplicates = r.smallInteger("semifinal_replicates", c.semifinalReplicates);
        r.requireRange("semifinal_replicates", c.semifinalReplicates, 1, 10);
        c.replicatedRounds = r.smallInteger("replicated_rounds", c.replicatedRounds);
        r.requireRange("replicated_rounds", c.replicatedRounds, 1, 10);
        c.starts = r.smallInteger("starts", c.starts);
        r.requireRange("starts", c.starts, 1, 100'000);
        c.maxSteps = r.smallInteger("max_steps", c.maxSteps);
        r.requireRange("max_steps", c.maxSteps, 1, 100'000);
        c.extensionSteps = r.smallInteger("extension_steps", c.extensionSteps);
        r.requireRange("extension_steps", c.extensionSteps, 0, 1000);
        c.expansion = r.boolean("expansion", c.expansion);
        c.clauses = r.boolean("clauses", c.clauses);
        c.unusedPredicates = r.boolean("unused_predicates", c.unusedPredicates);
        const std::int64_t seed = r.integer("seed", static_cast<std::int64_t>(c.seed));
        r.requireRange("seed", static_cast<double>(seed), 0, 9.0e18);
        c.seed = static_cast<std::uint64_t>(seed);
        const std::string dist = r.string("start_distribution", toString(c.startDistribution));
        if (dist == "bit-vectors")
            c.startDistribution = StartDistribution::BitVectors;
        else if (dist == "classes")
            c.startDistribution = StartDistribution::Classes;
        else
            r.fail("unknown start distribution '" + dist + "' (known: bit-vectors, classes)",
                   "start_distribution");
        r.rejectUnknown();
    }
    top.rejectUnknown();
    return ex;
}

Experiment loadExperiment(const std::filesystem::path& file,
                          const std::vector<std::string>& overrides)
{
    // An experiment is a few kilobytes; the cap keeps a wrong path from filling the memory.
    constexpr std::uintmax_t kMaxBytes = std::uintmax_t(16) << 20;
    return parseExperiment(readInputFile(file, "experiment", kMaxBytes), file, overrides);
}

namespace {

json ppoJson(const learn::PpoConfig& c)
{
    json out = {{"steps", c.steps},
                {"envs", c.envs},
                {"rollout_steps", c.rolloutSteps},
                {"minibatch", c.minibatch},
                {"epochs", c.epochs},
                {"learning_rate", c.learningRate},
                {"clip", c.clip},
                {"gae_lambda", c.gaeLambda},
                {"entropy_coef", c.entropyCoef},
                {"value_coef", c.valueCoef},
                {"max_grad_norm", c.maxGradNorm},
                {"hidden", c.hidden},
                {"activation", c.activation},
                {"log_std_init", c.logStdInit},
                {"state_dependent_std", c.stateDependentStd},
                {"normalize_observations", c.normalizeObservations},
                {"normalize_advantages", c.normalizeAdvantages},
                {"replicates", c.replicates}};
    // Written only when set, so that stored evaluations of earlier experiments keep their keys.
    if (c.features != "observation")
        out["features"] = c.features;
    return out;
}

json sacJson(const learn::SacConfig& c)
{
    return {{"steps", c.steps},
            {"buffer_size", c.bufferSize},
            {"batch", c.batch},
            {"learning_starts", c.learningStarts},
            {"learning_rate", c.learningRate},
            {"tau", c.tau},
            {"train_frequency", c.trainFrequency},
            {"gradient_steps", c.gradientSteps},
            {"hidden", c.hidden},
            {"her", c.her},
            {"her_sampled_goals", c.herSampledGoals},
            {"initial_alpha", c.initialAlpha},
            {"replicates", c.replicates}};
}

json learnerJson(const LearnerConfig& l)
{
    json out = {{"type", l.type},
                {"gamma", l.gamma},
                {"temperature", l.temperature},
                {"tolerance", l.tolerance},
                {"max_sweeps", l.maxSweeps},
                {"anderson_memory", l.andersonMemory},
                {"calibrate_temperature", l.calibrateTemperature},
                {"seed", l.seed}};
    // Written only when it is not the default, so that stores keep their evaluation contexts.
    if (l.keepReplicate != LearnerConfig::KeepReplicate::MostEntropic)
        out["keep_replicate"] = keepReplicateName(l.keepReplicate);
    if (l.candidateSeeds == LearnerConfig::CandidateSeeds::Shared)
        out["candidate_seeds"] = "shared";
    if (l.maxReplicates != 3)
        out["max_replicates"] = l.maxReplicates;
    if (l.warmStart)
        out["warm_start"] = true;
    if (!l.shareTwins)
        out["share_twins"] = false;
    if (l.kernels == learn::Kernels::Scalar)
        out["kernels"] = "scalar";
    // Only the settings of the learner in use, so that results files stay readable.
    if (l.type == "ppo")
        out["ppo"] = ppoJson(l.ppo);
    if (l.type == "sac")
        out["sac"] = sacJson(l.sac);
    return out;
}

std::string relativeTo(const std::filesystem::path& file, const std::filesystem::path& p)
{
    if (file.empty())
        return p.generic_string();
    std::error_code ec;
    const auto base = file.parent_path().empty() ? std::filesystem::path(".") : file.parent_path();
    auto rel = p.lexically_relative(base);
    if (rel.empty())
        return p.generic_string();
    return rel.generic_string();
}

json environmentJson(const Experiment& e)
{
    const auto& env = e.environment;
    json out = {{"type", env.type}};
    if (env.type == env::kPluginType)
        out["plugin"] = env.pluginGiven;
    if (env.type == env::python::kPythonType) {
        const json fields = json::parse(env.pythonFieldsJson);
        for (const auto& item : fields.items())
            out[item.key()] = item.value();
    }
    json settings = json::parse(env.settingsJson);
    if (env.builtin)
        for (const auto& name : env.builtin->fileSettings)
            if (const auto it = settings.find(name); it != settings.end() && it->is_string())
                *it = relativeTo(e.file, it->get<std::string>());
    if (env.builtin && !env.builtin->inlineSettings.empty()) {
        for (const auto& item : settings.items())
            out[item.key()] = item.value();
        return out;
    }
    // Written only when there are any that differ from a built-in's defaults, so that stored
    // evaluation contexts of the built-ins at their defaults stay the same (parking writes every
    // default, and wrote nothing before its lot became settings).
    if (!settings.empty() && env.settingsJson != env.defaultSettingsJson)
        out["settings"] = settings;
    return out;
}

json rewardJson(const automaton::RewardConfig& r)
{
    json out = {{"kind", automaton::toString(r.kind)}, {"scale", r.scale}, {"beta", r.beta}};
    // Written only when set, so that stored evaluation contexts of the paper's reward stay
    // the same.
    if (r.trapPenalty != 0.0)
        out["trap_penalty"] = r.trapPenalty;
    if (r.endPenalty != 0.0)
        out["end_penalty"] = r.endPenalty;
    return out;
}

} // namespace

json toCompleteJson(const Experiment& e)
{
    json out = toJson(e);
    auto& l = out["learner"];
    l["keep_replicate"] = keepReplicateName(e.learner.keepReplicate);
    l["candidate_seeds"] = e.learner.candidateSeeds == LearnerConfig::CandidateSeeds::Shared
                               ? "shared"
                               : "per-formula";
    l["max_replicates"] = e.learner.maxReplicates;
    l["ppo"] = ppoJson(e.learner.ppo);
    l["sac"] = sacJson(e.learner.sac);
    out["reward"]["trap_penalty"] = e.reward.trapPenalty;
    out["reward"]["end_penalty"] = e.reward.endPenalty;
    const auto& env = e.environment;
    const bool inlineSettings = env.builtin && !env.builtin->inlineSettings.empty();
    if (!inlineSettings && !out["environment"].contains("settings")) {
        const json settings = json::parse(env.settingsJson);
        if (!settings.empty())
            out["environment"]["settings"] = settings;
    }
    return out;
}

json toJson(const Experiment& e)
{
    json preds = json::array();
    for (const auto& p : e.predicates.all()) {
        json q = {{"name", p.name}, {"feature", p.feature}, {"threshold", p.threshold}};
        // Written only for '>', so that the JSON of every experiment before it stays the same.
        if (p.comparison != logic::Comparison::Less)
            q["comparison"] = logic::toString(p.comparison);
        if (!p.description.empty())
            q["description"] = p.description;
        preds.push_back(q);
    }
    json target = json::object();
    if (e.target.policy)
        target["policy"] = relativeTo(e.file, *e.target.policy);
    if (e.target.spec)
        target["spec"] = *e.target.spec;
    if (e.target.learner)
        target["learner"] = learnerJson(*e.target.learner);
    return {
        {"name", e.name},
        {"environment", environmentJson(e)},
        {"predicates", preds},
        {"target", target},
        {"learner", learnerJson(e.learner)},
        {"reward", rewardJson(e.reward)},
        {"evaluation",
         {{"kl", toString(e.evaluation.kl)},
          {"weighted", e.evaluation.weighted},
          {"states", toString(e.evaluation.states)},
          {"samples", e.evaluation.samples},
          {"continuous_kl", e.evaluation.clippedKl ? "clipped" : "pre-clip"},
          {"episodes", e.evaluation.episodes},
          {"return_threshold", e.evaluation.returnThreshold},
          {"near_tie_tolerance", e.evaluation.nearTieTolerance},
          {"fidelity", e.evaluation.fidelity},
          {"score", toString(e.evaluation.score)},
          {"gap_temperature",
           e.evaluation.gapTemperature > 0.0 ? json(e.evaluation.gapTemperature) : json("fit")},
          {"gap_states", e.evaluation.gapStates},
          {"gap_actions", e.evaluation.gapActions},
          {"gap_rollouts", e.evaluation.gapRollouts},
          {"gap_replicates", e.evaluation.gapReplicates}}},
        {"search",
         {{"strategy", toString(e.search.strategy)},
          {"budget_seconds", e.search.budgetSeconds},
          {"confirmations", e.search.confirmations},
          {"racing_rounds", e.search.racingRounds > 0 ? json(e.search.racingRounds) : json("auto")},
          {"semifinal_replicates", e.search.semifinalReplicates},
          {"replicated_rounds", e.search.replicatedRounds},
          {"starts", e.search.starts},
          {"max_steps", e.search.maxSteps},
          {"extension_steps", e.search.extensionSteps},
          {"expansion", e.search.expansion},
          {"clauses", e.search.clauses},
          {"unused_predicates", e.search.unusedPredicates},
          {"seed", e.search.seed},
          {"start_distribution", toString(e.search.startDistribution)}}},
    };
}

} // namespace ltlens
