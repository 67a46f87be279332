#include "event_wait.h"

#include <algorithm>

#include <QElapsedTimer>
#include <QEventLoop>
#include <QTimer>

namespace ltlens::gui {

void runEventsFor(int ms)
{
    QEventLoop loop;
    QTimer::singleShot(ms, &loop, &QEventLoop::quit);
    loop.exec();
}

bool waitForEvents(const std::function<bool()>& done, int timeoutMs)
{
    QElapsedTimer clock;
    clock.start();
    // Conditions change in slots, so checking every 10 ms costs nothing and wakes soon enough.
    while (!done() && clock.elapsed() < timeoutMs)
        runEventsFor(static_cast<int>(std::min<qint64>(10, timeoutMs - clock.elapsed())));
    return done();
}

} // namespace ltlens::gui
