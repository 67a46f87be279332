#pragma once

#include <functional>

namespace ltlens::gui {

// Runs the event loop until `done` holds or `timeoutMs` has passed, sleeping while there is
// nothing to do; returns done(). A loop of bare processEvents() calls never sleeps: it keeps a
// core busy polling, and the search workers, which run at a lower priority, then get the rest
// (a screenshot's search took six times as long beside one other busy process).
bool waitForEvents(const std::function<bool()>& done, int timeoutMs);

// Runs the event loop for `ms` milliseconds, sleeping while idle.
void runEventsFor(int ms);

} // namespace ltlens::gui
