// A plugin built for another SDK version: ltlens must refuse it before touching its descriptor.
#include <ltlens/plugin.h>

extern "C" __attribute__((visibility("default"))) LtlensPluginInfo ltlens_environment_plugin(void)
{
    return LtlensPluginInfo{ltlens::env::kSdkVersion + 1, nullptr};
}
