// libFuzzer target: whole policy files, LibTorch's zip and pickle readers included. Not in
// ctest: it finds memory errors inside LibTorch 1.13's import_ir_module that ltlens cannot fix
// (docs/errors.md); run it by hand (docs/testing.md).
#include "policy/policy_file.h"
#include "util/errors.h"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size)
{
    // TorchScript archives are read from files; /dev/shm keeps that in memory.
    static const std::filesystem::path file =
        std::filesystem::path(std::filesystem::exists("/dev/shm") ? "/dev/shm" : "/tmp") /
        ("ltlens-fuzz-policy-" + std::to_string(getpid()) + ".pt");
    {
        std::ofstream out(file, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    }
    try {
        const auto policy = ltlens::policy::TorchScriptPolicy::load(file);
        const auto& info = policy.info();
        if (info.obsDim > 0 && info.obsDim < 4096) {
            ltlens::policy::ObservationBatch obs =
                ltlens::policy::ObservationBatch::Zero(2, info.obsDim);
            if (info.actionKind == ltlens::policy::ActionKind::Discrete)
                (void)policy.logProbabilities(obs);
            else
                (void)policy.gaussian(obs);
        }
    } catch (const ltlens::InputError&) {
    }
    return 0;
}
