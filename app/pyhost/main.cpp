// ltlens-pyhost: serves one ltlens process's requests about a user's Python environment class over
// the socket it was given (--fd N), until that socket closes. Started by ltlens, never by users.
#include "python_host.h"

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

int main(int argc, char** argv)
{
    if (argc != 3 || std::strcmp(argv[1], "--fd") != 0) {
        std::fprintf(stderr,
                     "ltlens-pyhost: started by ltlens for python environments, not by hand\n");
        return 2;
    }
    const int fd = std::atoi(argv[2]);
    // Ctrl-C reaches the whole process group: ltlens stops its jobs and then closes this host;
    // the user's code must not see a KeyboardInterrupt in the middle of a step.
    std::signal(SIGINT, SIG_IGN);
    // The interpreter finds its prefix from its program name, which by default is looked up on
    // PATH: any other python3 there (pyenv, a venv) would lend its standard library to the
    // libpython this host links. Name the python3 it was built against.
    PyConfig config;
    PyConfig_InitPythonConfig(&config);
    config.install_signal_handlers = 0;
    PyConfig_SetBytesString(&config, &config.program_name, LTLENS_PYTHON_EXECUTABLE);
    namespace py = pybind11;
    py::scoped_interpreter interpreter(&config);
    ltlens::pyhost::PythonHost host;
    try {
        while (const auto request = ltlens::env::python::readFrame(fd))
            ltlens::env::python::writeFrame(fd, host.handle(*request));
    } catch (const std::exception& e) {
        std::fprintf(stderr, "ltlens-pyhost: %s\n", e.what());
        return 1;
    }
    return 0;
}
