#pragma once

// The one entry point of an environment plugin. A plugin is a shared library that defines it
// with LTLENS_ENVIRONMENT_PLUGIN(descriptor); ltlens finds it with dlsym, compares the SDK
// version before it touches anything else, then uses the descriptor.
//
//     const ltlens::env::EnvironmentType kPointMass{"point-mass", "...", &createPointMass};
//     LTLENS_ENVIRONMENT_PLUGIN(kPointMass)

#include <ltlens/environment.h>

extern "C" {

struct LtlensPluginInfo {
    int sdkVersion;          // the kSdkVersion the plugin was built with
    const void* descriptor;  // a const ltlens::env::EnvironmentType*, valid while it is loaded
};

typedef LtlensPluginInfo (*LtlensPluginEntry)(void);
}

#define LTLENS_PLUGIN_ENTRY_NAME "ltlens_environment_plugin"

#define LTLENS_ENVIRONMENT_PLUGIN(descriptor)                                                      \
    extern "C" __attribute__((visibility("default"))) LtlensPluginInfo ltlens_environment_plugin(  \
        void)                                                                                      \
    {                                                                                              \
        return LtlensPluginInfo{::ltlens::env::kSdkVersion,                                       \
                                static_cast<const void*>(&(descriptor))};                          \
    }
