#pragma once

#include "logic/explanation.h"

#include <QMetaType>

// Lets a canonical key travel in queued signals and QVariants (views run in the GUI thread, the
// search does not).
Q_DECLARE_METATYPE(ltlens::logic::CanonicalKey)
