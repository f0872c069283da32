#include "prearm_view.hpp"

#include <QHBoxLayout>
#include <QLabel>

#include "autopilot_view.hpp"

namespace pingpose::gs::ui {

PreArmView::PreArmView(QWidget* parent) : QWidget(parent) {
  auto* layout = new QHBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->setSpacing(4);
  title_ = new QLabel(tr("Pre-arm:"));
  title_->setObjectName("prearmTitle");
  layout->addWidget(title_);
  for (const char* key : {"pose", "link", "autopilot", "state"}) {
    auto* chip = new QLabel;
    chip->setObjectName(QString("prearm_%1").arg(key));
    chip->setTextFormat(Qt::PlainText);
    // A chip's width follows its text up to a limit; beyond it the text is cut, not wrapped
    // (the strip's height never changes).
    chip->setMaximumWidth(260);
    chips_[key] = chip;
    layout->addWidget(chip);
  }
  layout->addStretch(1);
}

void PreArmView::setChecklist(const PreArmChecklist& list) {
  list_ = list;
  for (const auto& c : list.checks) {
    auto it = chips_.find(c.key);
    if (it == chips_.end()) continue;
    QLabel* chip = it->second;
    const QString text = QString::fromStdString(c.label + ": " + c.value);
    const QString shown =
        chip->fontMetrics().elidedText(text, Qt::ElideRight, chip->maximumWidth() - 12);
    if (chip->text() != shown) chip->setText(shown);
    chip->setToolTip(text);
    const QString sheet = QString(
                              "QLabel { color: white; background: %1; padding: 2px 6px; "
                              "border-radius: 3px; }")
                              .arg(panelLevelBackground(c.level));
    if (chip->styleSheet() != sheet) chip->setStyleSheet(sheet);
  }
  // Once armed or flying the checklist is history: no verdict, the chips still inform.
  const PreArmCheck* state = list.check("state");
  const bool before_arming = state && state->level != PanelLevel::kNeutral;
  title_->setText(!before_arming ? tr("Pre-arm:")
                  : list.ready   ? tr("Pre-arm: ready")
                                 : tr("Pre-arm: not ready"));
}

}  // namespace pingpose::gs::ui
