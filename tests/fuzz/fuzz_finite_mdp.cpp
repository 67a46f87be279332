// libFuzzer target: the finite-MDP file format. Any bytes must read into a model that passes
// its checks, or throw an InputError, never anything else; a model read is written and read
// back. The seed corpus holds the bundled FrozenLake and CliffWalking models.
#include "env/finite_mdp/finite_mdp_file.h"
#include "util/errors.h"

#include <cstdint>
#include <filesystem>
#include <sstream>
#include <string>

#include <unistd.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    namespace fm = ltlens::env::finite_mdp;
    try {
        std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
        const fm::FiniteMdpData model = fm::readFiniteMdp(in, "fuzz.ltmdp");
        const auto file = std::filesystem::temp_directory_path() /
                          ("fuzz_finite_mdp_" + std::to_string(::getpid()) + ".ltmdp");
        fm::writeFiniteMdpFile(file, model);
        const fm::FiniteMdpData back = fm::readFiniteMdpFile(file);
        std::filesystem::remove(file);
        if (back.model->next != model.model->next || back.model->rowStart != model.model->rowStart)
            __builtin_trap(); // the format does not read back what it wrote
    } catch (const ltlens::InputError&) {
    }
    return 0;
}
