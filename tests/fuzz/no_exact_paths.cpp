// The fuzz harnesses read experiments and policy files; they run no search. Their build links the
// built-in environments' descriptors without the exact paths (which pull in the learners and the
// whole search layer), so the list of built-ins finds no hooks to run here.
#include "env/ctf/ctf_hooks.h"

namespace ltlens::env::ctf {

const search::ExactHooks& ctfHooks()
{
    static const search::ExactHooks none{};
    return none;
}

} // namespace ltlens::env::ctf
