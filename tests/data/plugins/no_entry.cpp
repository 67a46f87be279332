// A shared library that is no ltlens plugin: it lacks the entry point.
extern "C" __attribute__((visibility("default"))) int ltlens_test_not_a_plugin(void)
{
    return 42;
}
