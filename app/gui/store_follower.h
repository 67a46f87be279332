#pragma once

#include "store/run_result.h"
#include "store/run_store.h"

#include <cstdint>
#include <memory>
#include <string>

#include <QObject>
#include <QTimer>

namespace ltlens::gui {

// Keeps a stored run in view while another process (a cluster job, a second ltlens-cli) is still
// writing it: every few seconds, while its status is running, reads its summary and, when the
// run has moved on (more evaluations, a longer search, another status), the whole run again.
class StoreFollower : public QObject {
    Q_OBJECT
public:
    explicit StoreFollower(QObject* parent = nullptr, int intervalMs = 3000);
    // Follows `run` of `store` when it is still running; otherwise, or after stop(), nothing.
    // Returns whether it follows.
    bool follow(std::shared_ptr<store::RunStore> store, std::int64_t run);
    void stop();
    bool following() const { return m_timer.isActive(); }
    std::int64_t run() const { return m_run; }
    int intervalMs() const { return m_timer.interval(); }

public slots:
    void poll();

signals:
    // The run as the store has it now.
    void changed(const ltlens::store::RunResult& run);
    // It is no longer running: `status` is how it ended ("finished", "stopped", "failed").
    void ended(const QString& status);
    // The store cannot be read any more.
    void failed(const QString& message);

private:
    // What tells a moved run from a still one.
    static std::string fingerprintOf(const store::RunSummary& s);

    QTimer m_timer;
    std::shared_ptr<store::RunStore> m_store;
    std::int64_t m_run = 0;
    std::string m_fingerprint;
};

} // namespace ltlens::gui
