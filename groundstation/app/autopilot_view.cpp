#include "autopilot_view.hpp"

#include <QApplication>
#include <QGridLayout>
#include <QLabel>
#include <QVBoxLayout>

namespace pingpose::gs::ui {

QString panelLevelColour(PanelLevel level) {
  switch (level) {
    case PanelLevel::kNeutral:  // the palette's text: readable on dark and light palettes
      return QApplication::palette().color(QPalette::WindowText).name();
    case PanelLevel::kGood:
      return "#1a7f3c";
    case PanelLevel::kWarning:
      return "#b35c00";
    case PanelLevel::kBad:
      return "#c81e1e";
  }
  return "#212529";
}

QString panelLevelBackground(PanelLevel level) {
  switch (level) {
    case PanelLevel::kNeutral:
      return "#6c757d";
    case PanelLevel::kGood:
      return "#1e9e48";
    case PanelLevel::kWarning:
      return "#d9822b";
    case PanelLevel::kBad:
      return "#c81e1e";
  }
  return "#6c757d";
}

AutopilotView::AutopilotView(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(6, 4, 6, 4);
  layout->setSpacing(4);
  headline_ = new QLabel;
  headline_->setObjectName("autopilotHeadline");
  headline_->setAlignment(Qt::AlignCenter);
  layout->addWidget(headline_);
  empty_ =
      new QLabel(tr("No autopilot status: the agent's vehicle has no autopilot of its "
                    "own (the simulator), or no status has arrived."));
  empty_->setObjectName("autopilotEmpty");
  empty_->setWordWrap(true);
  layout->addWidget(empty_);
  grid_ = new QGridLayout;
  grid_->setHorizontalSpacing(10);
  grid_->setVerticalSpacing(2);
  grid_->setColumnStretch(1, 1);
  layout->addLayout(grid_);
  layout->addStretch(1);
  display(panel_);
}

QLabel* AutopilotView::valueLabel(const std::string& key) const {
  const auto it = rows_.find(key);
  return it == rows_.end() ? nullptr : it->second.second;
}

void AutopilotView::refresh(const GroundSession& session) {
  const auto age = session.autopilotAgeS();
  const bool lost = session.link().state == LinkStatus::State::kLost;
  const bool stale = (age && *age > kAutopilotStaleS) || lost;
  // A stale status's age keeps growing: its text is redone at the caller's rate.
  if (session.autopilotVersion() == version_seen_ && stale == stale_seen_ && !stale) return;
  version_seen_ = session.autopilotVersion();
  stale_seen_ = stale;
  display(autopilotPanel(session.autopilot(), age, kAutopilotStaleS, lost));
}

void AutopilotView::display(const AutopilotPanel& panel) {
  panel_ = panel;
  headline_->setVisible(panel.present);
  empty_->setVisible(!panel.present);
  headline_->setText(QString::fromStdString(panel.headline));
  const QString sheet = QString(
                            "QLabel { background: %1; color: white; font-size: 13pt; "
                            "font-weight: bold; padding: 3px 8px; border-radius: 3px; }")
                            .arg(panelLevelBackground(panel.headline_level));
  if (headline_->styleSheet() != sheet) headline_->setStyleSheet(sheet);
  for (auto& [key, labels] : rows_) {
    labels.first->setVisible(false);
    labels.second->setVisible(false);
  }
  for (const PanelRow& r : panel.rows) {
    auto it = rows_.find(r.key);
    if (it == rows_.end()) {
      auto* label = new QLabel;
      label->setObjectName(QString::fromStdString("autopilotLabel_" + r.key));
      label->setStyleSheet("QLabel { color: #495057; }");
      auto* value = new QLabel;
      value->setObjectName(QString::fromStdString("autopilot_" + r.key));
      value->setTextInteractionFlags(Qt::TextSelectableByMouse);
      value->setWordWrap(true);
      const int row = grid_->rowCount();
      grid_->addWidget(label, row, 0, Qt::AlignLeft | Qt::AlignTop);
      grid_->addWidget(value, row, 1);
      it = rows_.emplace(r.key, std::make_pair(label, value)).first;
    }
    auto [label, value] = it->second;
    label->setText(QString::fromStdString(r.label));
    value->setText(QString::fromStdString(r.value));
    const bool emphasise = r.level == PanelLevel::kBad || r.level == PanelLevel::kWarning ||
                           r.key == "armed" || r.key == "link";
    const QString style = QString("QLabel { color: %1; font-weight: %2; }")
                              .arg(panelLevelColour(r.level), emphasise ? "bold" : "normal");
    if (value->styleSheet() != style) value->setStyleSheet(style);
    label->setVisible(true);
    value->setVisible(true);
  }
}

}  // namespace pingpose::gs::ui
