#pragma once
// Runs the real ltlens-cli binary (LTLENS_CLI_PATH) for the tests that check its output and
// exit codes.
#include "test_timing.h"

#include <QProcess>
#include <QString>
#include <QStringList>

namespace ltlens::testing {

struct CliResult {
    int code = 0; // exit code; -1 on timeout, -2 when the process crashed
    QString out;
    QString err;
};

inline CliResult runCli(const QStringList& args, int timeoutMs = 120000)
{
    QProcess p;
    p.start(LTLENS_CLI_PATH, args);
    if (!p.waitForFinished(scaledMs(timeoutMs))) {
        p.kill();
        p.waitForFinished();
        return {-1, {}, "timeout"};
    }
    return {p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -2,
            QString::fromUtf8(p.readAllStandardOutput()),
            QString::fromUtf8(p.readAllStandardError())};
}

} // namespace ltlens::testing
