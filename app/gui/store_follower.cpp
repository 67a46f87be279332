#include "store_follower.h"

namespace ltlens::gui {

StoreFollower::StoreFollower(QObject* parent, int intervalMs)
    : QObject(parent)
{
    m_timer.setInterval(intervalMs);
    connect(&m_timer, &QTimer::timeout, this, &StoreFollower::poll);
}

std::string StoreFollower::fingerprintOf(const store::RunSummary& s)
{
    return std::string(store::toString(s.status)) + " " + std::to_string(s.evaluations) + " " +
           std::to_string(s.searches) + " " + s.updated;
}

bool StoreFollower::follow(std::shared_ptr<store::RunStore> st, std::int64_t run)
{
    stop();
    if (!st)
        return false;
    for (const auto& s : st->runs())
        if (s.id == run && s.status == store::RunStatus::Running) {
            m_store = std::move(st);
            m_run = run;
            m_fingerprint = fingerprintOf(s);
            m_timer.start();
            return true;
        }
    return false;
}

void StoreFollower::stop()
{
    m_timer.stop();
    m_store.reset();
    m_run = 0;
}

void StoreFollower::poll()
{
    if (!m_store)
        return;
    try {
        for (const auto& s : m_store->runs()) {
            if (s.id != m_run)
                continue;
            const auto fingerprint = fingerprintOf(s);
            if (fingerprint == m_fingerprint)
                return;
            m_fingerprint = fingerprint;
            const auto st = m_store; // a slot of changed() may stop following
            emit changed(st->loadRun(m_run));
            if (s.status != store::RunStatus::Running) {
                stop();
                emit ended(QString::fromUtf8(store::toString(s.status)));
            }
            return;
        }
        stop();
        emit failed(tr("the run is no longer in the store"));
    } catch (const std::exception& e) {
        stop();
        emit failed(QString::fromStdString(e.what()));
    }
}

} // namespace ltlens::gui
