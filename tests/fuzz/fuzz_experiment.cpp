// libFuzzer target: the experiment parser, with and without --set overrides. Any input is an
// experiment or an InputError.
#include "experiment/experiment.h"
#include "util/errors.h"

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size)
{
    const std::string text(reinterpret_cast<const char*>(data), size);
    // The corpus' experiments name maps relative to the repository's resources.
    static const std::filesystem::path file = LTLENS_SOURCE_DIR "/resources/experiments/fuzz.json";
    try {
        const auto ex = ltlens::parseExperiment(text, file);
        (void)ltlens::toJson(ex);
    } catch (const ltlens::InputError&) {
    }
    // The same bytes as a --set value.
    try {
        (void)ltlens::parseExperiment("{}", file, {"learner.temperature=" + text.substr(0, 64)});
    } catch (const ltlens::InputError&) {
    }
    return 0;
}
