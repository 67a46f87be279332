// libFuzzer target: the capture-the-flag map parser. Any input is a map or an InputError.
#include "env/ctf/ctf_model.h"
#include "util/errors.h"

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size)
{
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const auto map = ltlens::env::ctf::Map::parse(text, "fuzz.txt");
        (void)map;
    } catch (const ltlens::InputError&) {
    }
    return 0;
}
