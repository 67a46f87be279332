#pragma once
// Reads a JSON file a test's command wrote; a missing or unparsable file gives a discarded value,
// so the test's own checks fail with its message rather than an exception.
#include <nlohmann/json.hpp>

#include <QFile>
#include <QString>

namespace ltlens::testing {

inline nlohmann::json readJson(const QString& path)
{
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly))
        return {};
    return nlohmann::json::parse(f.readAll().toStdString(), nullptr, false);
}

} // namespace ltlens::testing
