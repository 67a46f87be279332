#include "env/finite_mdp/finite_mdp_file.h"

#include "env/finite_model_check.h"
#include "util/errors.h"
#include "util/memory_limit.h"

#include <nlohmann/json.hpp>

#include <bit>
#include <cctype>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>

namespace ltlens::env::finite_mdp {

static_assert(std::endian::native == std::endian::little,
              "the format's arrays are little-endian and are read without conversion");

namespace {

using json = nlohmann::json;

constexpr std::int64_t kMaxHeaderBytes = std::int64_t{16} << 20;
// A state is observed as one float (its index), exact up to 2^24.
constexpr std::int64_t kMaxStates = std::int64_t{1} << 24;
constexpr std::int64_t kMaxActions = 1 << 16;
constexpr std::int64_t kMaxTransitions = std::numeric_limits<std::int32_t>::max();

class HeaderReader {
public:
    HeaderReader(const std::string& file, const json& header)
        : m_file(file)
        , m_header(header)
    {}

    [[noreturn]] void fail(const std::string& field, const std::string& message) const
    {
        throw InputError(m_file + ": " + field + ": " + message);
    }
    std::int64_t integer(const std::string& field, std::int64_t lo, std::int64_t hi) const
    {
        const auto it = m_header.find(field);
        if (it == m_header.end())
            fail(field, "missing");
        if (!it->is_number_integer() || it->get<std::int64_t>() < lo || it->get<std::int64_t>() > hi)
            fail(field, "expected an integer from " + std::to_string(lo) + " to " +
                            std::to_string(hi) + ", got " + it->dump());
        return it->get<std::int64_t>();
    }
    std::string text(const std::string& field) const
    {
        const auto it = m_header.find(field);
        if (it == m_header.end())
            return {};
        if (!it->is_string())
            fail(field, "expected a string, got " + it->dump());
        return it->get<std::string>();
    }
    // An optional array of exactly `count` strings.
    std::vector<std::string> strings(const std::string& field, std::int64_t count) const
    {
        const auto it = m_header.find(field);
        if (it == m_header.end())
            return {};
        if (!it->is_array() || static_cast<std::int64_t>(it->size()) != count)
            fail(field, "expected an array of " + std::to_string(count) + " strings");
        std::vector<std::string> out;
        for (size_t i = 0; i < it->size(); ++i) {
            if (!(*it)[i].is_string())
                fail(field + "[" + std::to_string(i) + "]", "expected a string");
            out.push_back((*it)[i].get<std::string>());
        }
        return out;
    }
    const json* find(const std::string& field) const
    {
        const auto it = m_header.find(field);
        return it == m_header.end() ? nullptr : &*it;
    }

private:
    const std::string& m_file;
    const json& m_header;
};

// A string field of an object; empty when it is missing or not a string (json::value throws for
// a field of another type).
std::string stringField(const json& object, const char* key)
{
    const auto it = object.find(key);
    return it != object.end() && it->is_string() ? it->get<std::string>() : std::string();
}

bool isIdentifier(const std::string& name)
{
    if (name.empty() || std::isdigit(static_cast<unsigned char>(name[0])))
        return false;
    for (char c : name)
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_')
            return false;
    return true;
}

std::vector<Feature> readFeatures(const HeaderReader& h)
{
    const json* given = h.find("features");
    if (!given || !given->is_array() || given->empty())
        h.fail("features", "expected a non-empty array of {\"name\", \"unit\", \"description\"}");
    std::vector<Feature> out;
    std::set<std::string> seen;
    for (size_t k = 0; k < given->size(); ++k) {
        const json& f = (*given)[k];
        const std::string field = "features[" + std::to_string(k) + "]";
        if (!f.is_object() || !f.contains("name") || !f.at("name").is_string())
            h.fail(field, "expected an object with a string \"name\"");
        for (const char* key : {"unit", "description"})
            if (f.contains(key) && !f.at(key).is_string())
                h.fail(field + "." + key, "expected a string, got " + f.at(key).dump());
        Feature feature{f.at("name").get<std::string>(), stringField(f, "unit"),
                        stringField(f, "description")};
        if (!isIdentifier(feature.name))
            h.fail(field + ".name", "'" + feature.name +
                                        "' is not a name (letters, digits and _, not first a digit)");
        if (!seen.insert(feature.name).second)
            h.fail(field + ".name", "'" + feature.name + "' is named twice");
        out.push_back(std::move(feature));
    }
    return out;
}

void readGrid(const HeaderReader& h, FiniteMdpData& data)
{
    const json* grid = h.find("grid");
    if (!grid)
        return;
    if (!grid->is_object() || !grid->contains("rows") || !grid->at("rows").is_array() ||
        grid->at("rows").empty())
        h.fail("grid.rows", "expected a non-empty array of strings");
    for (const json& row : grid->at("rows")) {
        if (!row.is_string() || row.get<std::string>().empty())
            h.fail("grid.rows", "expected a non-empty array of non-empty strings");
        data.gridRows.push_back(row.get<std::string>());
    }
    if (const auto it = grid->find("roles"); it != grid->end()) {
        if (!it->is_object())
            h.fail("grid.roles", "expected an object from one character to a role");
        for (const auto& [key, role] : it->items()) {
            if (key.size() != 1 || !role.is_string())
                h.fail("grid.roles." + key, "expected one character mapped to a role (a string)");
            data.gridRoles[key[0]] = role.get<std::string>();
        }
    }
}

// Where an array lies in the data section, checked against its expected type and count.
struct ArraySlot {
    std::int64_t offset = 0;
    std::int64_t bytes = 0;
};

ArraySlot arraySlot(const HeaderReader& h, const std::string& name, const std::string& dtype,
                    std::int64_t elementBytes, std::int64_t count, std::int64_t dataBytes)
{
    const json* arrays = h.find("arrays");
    if (!arrays || !arrays->is_object())
        h.fail("arrays", "expected an object of {\"dtype\", \"count\", \"offset\"}");
    const std::string field = "arrays." + name;
    const auto it = arrays->find(name);
    if (it == arrays->end() || !it->is_object())
        h.fail(field, "missing");
    if (stringField(*it, "dtype") != dtype)
        h.fail(field + ".dtype", "expected \"" + dtype + "\", got " +
                                     (it->contains("dtype") ? it->at("dtype").dump() : "nothing"));
    const json& c = it->contains("count") ? it->at("count") : json();
    if (!c.is_number_integer() || c.get<std::int64_t>() != count)
        h.fail(field + ".count", (c.is_null() ? std::string("missing") : c.dump()) +
                                     " disagrees with the header's sizes, which give " +
                                     std::to_string(count));
    const json& o = it->contains("offset") ? it->at("offset") : json();
    if (!o.is_number_integer() || o.get<std::int64_t>() < 0 || o.get<std::int64_t>() % 8 != 0)
        h.fail(field + ".offset", "expected a non-negative multiple of 8");
    const ArraySlot slot{o.get<std::int64_t>(), count * elementBytes};
    if (slot.offset > dataBytes || slot.bytes > dataBytes - slot.offset)
        h.fail(field, "bytes " + std::to_string(slot.offset) + " to " +
                          std::to_string(slot.offset + slot.bytes) + " lie beyond the file's " +
                          std::to_string(dataBytes) + " bytes of data");
    return slot;
}

template <class T>
void readArray(std::istream& in, std::int64_t dataStart, const ArraySlot& slot,
               std::vector<T>& out, const std::string& file, const std::string& name)
{
    out.resize(static_cast<size_t>(slot.bytes) / sizeof(T));
    in.clear();
    in.seekg(dataStart + slot.offset);
    if (!in.read(reinterpret_cast<char*>(out.data()), slot.bytes))
        throw InputError(file + ": arrays." + name + ": the file ends inside the array");
}

struct Sizes {
    std::int64_t states, actions, transitions, initial, features;
    bool position;
};

double modelBytes(const Sizes& n)
{
    return 8.0 * static_cast<double>(n.states * n.actions + 1) + 12.0 * n.transitions +
           12.0 * n.initial + static_cast<double>(n.states) * (1.0 + 8.0 * n.features) +
           (n.position ? 16.0 * n.states : 0.0);
}

json readHeader(std::istream& in, const std::string& file)
{
    std::string magic, sizeLine;
    if (!std::getline(in, magic) || magic.rfind("ltlens-finite-mdp ", 0) != 0)
        throw InputError(file + ": not a finite-MDP file (it does not start with '" +
                         std::string(kMagic) + "')");
    if (magic != kMagic)
        throw InputError(file + ": format version '" + magic.substr(18) +
                         "' is not known; this ltlens reads version 1");
    std::getline(in, sizeLine);
    std::int64_t size = -1;
    if (!sizeLine.empty() && sizeLine.size() <= 9 &&
        sizeLine.find_first_not_of("0123456789") == std::string::npos)
        size = std::stoll(sizeLine);
    if (size < 2 || size > kMaxHeaderBytes)
        throw InputError(file + ": line 2: expected the header's size in bytes (at most " +
                         std::to_string(kMaxHeaderBytes) + "), got '" + sizeLine + "'");
    std::string text(static_cast<size_t>(size), '\0');
    if (!in.read(text.data(), size))
        throw InputError(file + ": the file ends inside its " + std::to_string(size) +
                         "-byte header");
    json header = json::parse(text, nullptr, false);
    if (header.is_discarded() || !header.is_object())
        throw InputError(file + ": header: not a JSON object");
    return header;
}

} // namespace

FiniteMdpData readFiniteMdpFile(const std::filesystem::path& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw InputError(path.string() + ": cannot be read");
    return readFiniteMdp(in, path.string());
}

FiniteMdpData readFiniteMdp(std::istream& in, const std::string& file)
{
    const json header = readHeader(in, file);
    const std::int64_t dataStart = in.tellg();
    in.seekg(0, std::ios::end);
    const std::int64_t dataBytes = static_cast<std::int64_t>(in.tellg()) - dataStart;

    const HeaderReader h(file, header);
    FiniteMdpData data;
    auto m = std::make_shared<FiniteModel>();
    const std::int64_t states = h.integer("states", 1, kMaxStates);
    const std::int64_t actions = h.integer("actions", 1, kMaxActions);
    const std::int64_t transitions = h.integer("transitions", 0, kMaxTransitions);
    const std::int64_t initial = h.integer("initial", 1, states);
    m->horizon = static_cast<int>(h.integer("horizon", 1, 1 << 30));
    m->stateCount = static_cast<int>(states);
    m->actionCount = static_cast<int>(actions);
    m->actionNames = h.strings("action_names", actions);
    data.features = readFeatures(h);
    data.stateNames = h.strings("state_names", states);
    data.title = h.text("title");
    data.description = h.text("description");
    readGrid(h, data);
    const auto features = static_cast<std::int64_t>(data.features.size());
    const json* arrays = h.find("arrays");
    const bool position = arrays && arrays->is_object() && arrays->contains("position");
    requireMemory(modelBytes({states, actions, transitions, initial, features, position}), file,
                  "the finite model (" + std::to_string(states) + " states, " +
                      std::to_string(transitions) + " transitions)");

    const auto slot = [&](const char* name, const char* dtype, std::int64_t bytes,
                          std::int64_t count) {
        return arraySlot(h, name, dtype, bytes, count, dataBytes);
    };
    const ArraySlot rows = slot("row_start", "int64", 8, states * actions + 1);
    const ArraySlot next = slot("next", "int32", 4, transitions);
    const ArraySlot probability = slot("probability", "float64", 8, transitions);
    const ArraySlot initialState = slot("initial_state", "int32", 4, initial);
    const ArraySlot initialProbability = slot("initial_probability", "float64", 8, initial);
    const ArraySlot terminal = slot("terminal", "uint8", 1, states);
    const ArraySlot featureValues = slot("features", "float64", 8, states * features);
    readArray(in, dataStart, rows, m->rowStart, file, "row_start");
    readArray(in, dataStart, next, m->next, file, "next");
    readArray(in, dataStart, probability, m->probability, file, "probability");
    std::vector<std::int32_t> initialStates;
    std::vector<double> initialProbabilities;
    readArray(in, dataStart, initialState, initialStates, file, "initial_state");
    readArray(in, dataStart, initialProbability, initialProbabilities, file, "initial_probability");
    for (size_t i = 0; i < initialStates.size(); ++i)
        m->initial.emplace_back(initialStates[i], initialProbabilities[i]);
    readArray(in, dataStart, terminal, m->terminal, file, "terminal");
    readArray(in, dataStart, featureValues, m->featureValues, file, "features");
    if (position)
        readArray(in, dataStart, slot("position", "float64", 8, 2 * states), data.position, file,
                  "position");
    if (m->rowStart.back() != transitions)
        h.fail("arrays.row_start", "ends at " + std::to_string(m->rowStart.back()) +
                                       ", not at the " + std::to_string(transitions) +
                                       " transitions");
    for (const std::uint8_t t : m->terminal)
        if (t > 1)
            h.fail("arrays.terminal", "holds " + std::to_string(t) + "; expected 0 or 1");
    m->featureCount = static_cast<int>(features);
    validateFiniteModel(*m, m->featureCount, file);
    data.model = std::move(m);
    return data;
}

namespace {

struct ArrayOut {
    std::string name, dtype;
    const void* bytes;
    std::int64_t count, elementBytes;
};

} // namespace

void writeFiniteMdpFile(const std::filesystem::path& path, const FiniteMdpData& data)
{
    const FiniteModel& m = *data.model;
    std::vector<std::int32_t> initialStates;
    std::vector<double> initialProbabilities;
    for (const auto& [s, p] : m.initial) {
        initialStates.push_back(s);
        initialProbabilities.push_back(p);
    }
    std::vector<ArrayOut> arrays = {
        {"row_start", "int64", m.rowStart.data(), static_cast<std::int64_t>(m.rowStart.size()), 8},
        {"next", "int32", m.next.data(), static_cast<std::int64_t>(m.next.size()), 4},
        {"probability", "float64", m.probability.data(),
         static_cast<std::int64_t>(m.probability.size()), 8},
        {"initial_state", "int32", initialStates.data(),
         static_cast<std::int64_t>(initialStates.size()), 4},
        {"initial_probability", "float64", initialProbabilities.data(),
         static_cast<std::int64_t>(initialProbabilities.size()), 8},
        {"terminal", "uint8", m.terminal.data(), static_cast<std::int64_t>(m.terminal.size()), 1},
        {"features", "float64", m.featureValues.data(),
         static_cast<std::int64_t>(m.featureValues.size()), 8},
    };
    if (!data.position.empty())
        arrays.push_back({"position", "float64", data.position.data(),
                          static_cast<std::int64_t>(data.position.size()), 8});
    json header = {{"states", m.stateCount},        {"actions", m.actionCount},
                   {"transitions", m.next.size()}, {"initial", m.initial.size()},
                   {"horizon", m.horizon},          {"arrays", json::object()}};
    json features = json::array();
    for (const auto& f : data.features)
        features.push_back({{"name", f.name}, {"unit", f.unit}, {"description", f.description}});
    header["features"] = features;
    if (!m.actionNames.empty())
        header["action_names"] = m.actionNames;
    if (!data.stateNames.empty())
        header["state_names"] = data.stateNames;
    if (!data.title.empty())
        header["title"] = data.title;
    if (!data.description.empty())
        header["description"] = data.description;
    if (!data.gridRows.empty()) {
        json roles = json::object();
        for (const auto& [c, role] : data.gridRoles)
            roles[std::string(1, c)] = role;
        header["grid"] = {{"rows", data.gridRows}, {"roles", roles}};
    }
    std::int64_t offset = 0;
    for (const auto& a : arrays) {
        header["arrays"][a.name] = {{"dtype", a.dtype}, {"count", a.count}, {"offset", offset}};
        offset += (a.count * a.elementBytes + 7) / 8 * 8;
    }
    const std::string text = header.dump();
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << kMagic << '\n' << text.size() << '\n' << text;
    const char zeros[8] = {};
    for (const auto& a : arrays) {
        const std::int64_t bytes = a.count * a.elementBytes;
        out.write(static_cast<const char*>(a.bytes), bytes);
        out.write(zeros, (8 - bytes % 8) % 8);
    }
    if (!out.flush())
        throw InputError(path.string() + ": cannot be written");
}

} // namespace ltlens::env::finite_mdp
