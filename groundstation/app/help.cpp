#include "help.hpp"

#include <qcustomplot.h>
#include <QAction>
#include <QWidget>
#include <algorithm>
#include <vector>

#include "pingpose/gs/recording.hpp"
#include "pingpose/protocol/messages.hpp"
#include "pingpose/session/format.hpp"

namespace pingpose::gs::ui {

QString aboutText(const LinkStatus& agent, bool live) {
  QString agent_text = QObject::tr("not connected");
  if (live && agent.session_id) {
    agent_text = QObject::tr("session %1, configuration version %2, %3")
                     .arg(QString::number(*agent.session_id, 16).rightJustified(16, '0'))
                     .arg(agent.config_version ? QString::number(*agent.config_version) : "?")
                     .arg(agent.simulating ? QObject::tr("flying the simulator")
                                           : QObject::tr("flying a vehicle"));
  }
  return QObject::tr(
             "<h3>pingpose-gs %1</h3>"
             "<p>The ground station of pingpose: onboard 6-DOF pose from four table-tennis "
             "balls (Masselli &amp; Zell) and autonomous flight on it.</p>"
             "<table>"
             "<tr><td>link protocol</td><td>version %2</td></tr>"
             "<tr><td>session files</td><td>format version %3</td></tr>"
             "<tr><td>Qt</td><td>%4 (built with %5)</td></tr>"
             "<tr><td>QCustomPlot</td><td>%6</td></tr>"
             "<tr><td>agent</td><td>%7</td></tr>"
             "</table>")
      .arg(kGroundStationVersion)
      .arg(protocol::kProtocolVersion)
      .arg(session::kFormatVersion)
      .arg(qVersion(), QT_VERSION_STR, QCUSTOMPLOT_VERSION_STR, agent_text);
}

QString shortcutsText(const QWidget& window) {
  std::vector<std::pair<QString, QString>> rows;
  for (const QAction* a : window.findChildren<QAction*>()) {
    if (a->shortcuts().isEmpty()) continue;
    QStringList keys;
    for (const QKeySequence& k : a->shortcuts()) keys << k.toString(QKeySequence::NativeText);
    QString name = a->text();
    name.remove('&');
    rows.emplace_back(name, keys.join(", "));
  }
  std::sort(rows.begin(), rows.end());
  rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
  QString html = "<table cellpadding=\"3\">";
  for (const auto& [name, keys] : rows)
    html += QString("<tr><td><b>%1</b></td><td>%2</td></tr>").arg(keys.toHtmlEscaped(), name);
  return html + "</table>";
}

}  // namespace pingpose::gs::ui
