#pragma once
// Help > About and Help > Keyboard shortcuts: texts built from what the program is and has
// (versions compiled in and running, the window's own actions), so they cannot go stale.
#include <QString>

#include "pingpose/gs/session.hpp"

class QWidget;

namespace pingpose::gs::ui {

// Versions: the ground station, the link protocol, the session file format, Qt (compiled
// against and running), QCustomPlot; and of the connected agent what its link says (session
// id, configuration version, simulator or vehicle). HTML.
QString aboutText(const LinkStatus& agent, bool live);

// Every action of the window with a shortcut: "F12, Ctrl+Space  Emergency stop", one per
// row, sorted by name. HTML table.
QString shortcutsText(const QWidget& window);

}  // namespace pingpose::gs::ui
