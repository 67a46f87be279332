// The fuzz harnesses read experiments and policy files; they run no search. Their build links the
// environments' descriptors without the exact paths (which pull in the learners and the whole
// search layer), so neither the list of built-ins nor a finite model finds hooks to run here.
#include "env/ctf/ctf_hooks.h"
#include "search/finite_setup.h"

namespace ltlens::env::ctf {

const search::ExactHooks& ctfHooks()
{
    static const search::ExactHooks none{};
    return none;
}

} // namespace ltlens::env::ctf

namespace ltlens::search {

const ExactHooks& finiteModelHooks()
{
    static const ExactHooks none{};
    return none;
}

} // namespace ltlens::search
