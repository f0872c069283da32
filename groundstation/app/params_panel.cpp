#include "params_panel.hpp"

#include "gains_panel.hpp"

#include <QCheckBox>
#include <QFile>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QTableWidget>
#include <QTextStream>
#include <QVBoxLayout>
#include <fstream>
#include <sstream>

namespace pingpose::gs::ui {

namespace {
const QColor kEdited(255, 224, 138);  // as the gains panel: edited, not applied
const QColor kError(255, 156, 156);
}  // namespace

ParamsPanel::ParamsPanel(SendFn send, ConfirmFn* confirm, QWidget* parent)
    : QWidget(parent), send_(std::move(send)), confirm_(confirm) {
  auto* layout = new QVBoxLayout(this);
  auto* top = new QHBoxLayout;
  filter_ = new QLineEdit;
  filter_->setObjectName("paramsFilter");
  filter_->setPlaceholderText(tr("filter keys and descriptions (e.g. control.roll, envelope)"));
  filter_->setClearButtonEnabled(true);
  only_changed_ = new QCheckBox(tr("only different from default or edited"));
  only_changed_->setObjectName("paramsOnlyChanged");
  top->addWidget(filter_, 1);
  top->addWidget(only_changed_);
  layout->addLayout(top);

  table_ = new QTableWidget(0, kColumns);
  table_->setObjectName("paramsTable");
  table_->setHorizontalHeaderLabels({tr("key"), tr("value"), tr("unit"), tr("default"), tr("range"),
                                     tr("applies"), tr("description")});
  table_->verticalHeader()->setVisible(false);
  table_->horizontalHeader()->setStretchLastSection(true);
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->setEditTriggers(QAbstractItemView::DoubleClicked | QAbstractItemView::EditKeyPressed |
                          QAbstractItemView::AnyKeyPressed);
  table_->setWordWrap(false);
  layout->addWidget(table_, 1);

  auto* buttons = new QHBoxLayout;
  auto* apply = new QPushButton(tr("Apply live"));
  apply->setObjectName("paramsApply");
  apply->setToolTip(tr("Send the edits of live keys (gains, colour thresholds, thumbnails)"));
  auto* revert = new QPushButton(tr("Revert"));
  revert->setObjectName("paramsRevert");
  auto* fetch = new QPushButton(tr("Read from agent"));
  auto* save = new QPushButton(tr("Save file..."));
  save->setToolTip(
      tr("The keys that differ from the defaults, edits included: a file for "
         "pingpose-agent --config"));
  auto* load = new QPushButton(tr("Load file..."));
  load->setToolTip(tr("A configuration file: its values become edits (not applied yet)"));
  for (QWidget* w : std::initializer_list<QWidget*>{apply, revert, fetch, save, load})
    buttons->addWidget(w);
  summary_ = new QLabel;
  summary_->setObjectName("paramsSummary");
  buttons->addWidget(summary_, 1);
  layout->addLayout(buttons);
  message_ = new QLabel(tr("waiting for the agent's schema (get_schema)"));
  message_->setObjectName("paramsMessage");
  message_->setWordWrap(true);
  layout->addWidget(message_);

  connect(filter_, &QLineEdit::textChanged, this, [this] { updateFilter(); });
  connect(only_changed_, &QCheckBox::toggled, this, [this] { updateFilter(); });
  connect(table_, &QTableWidget::itemChanged, this, [this](QTableWidgetItem* item) {
    if (updating_ || item->column() != kValue) return;
    const std::size_t i = static_cast<std::size_t>(item->row());
    if (i >= model_.size()) return;
    editValue(model_.spec(i).key, item->text().trimmed().toStdString());
  });
  connect(apply, &QPushButton::clicked, this, [this] { applyLive(); });
  connect(revert, &QPushButton::clicked, this, [this] { revertAll(); });
  connect(fetch, &QPushButton::clicked, this, [this] { emit fetchRequested(); });
  connect(save, &QPushButton::clicked, this, [this] {
    const QString path = QFileDialog::getSaveFileName(this, tr("Save agent configuration"),
                                                      QString(), tr("YAML (*.yaml *.yml)"));
    if (!path.isEmpty()) saveFile(path, true);
  });
  connect(load, &QPushButton::clicked, this, [this] {
    const QString path = QFileDialog::getOpenFileName(this, tr("Load agent configuration"),
                                                      QString(), tr("YAML (*.yaml *.yml)"));
    if (!path.isEmpty()) loadFile(path);
  });
}

void ParamsPanel::showMessage(const QString& text, bool error) {
  message_->setText(text);
  message_->setStyleSheet(error ? "color: rgb(200,30,30);" : QString());
}

QString ParamsPanel::message() const {
  return message_->text();
}

std::optional<std::string> ParamsPanel::setSchema(const std::string& yaml) {
  auto schema = parseSchema(yaml);
  if (!schema) {
    showMessage(QString::fromStdString(schema.error()), true);
    return schema.error();
  }
  setSchema(std::move(schema.value()));
  return std::nullopt;
}

void ParamsPanel::setSchema(std::vector<ParamSpec> schema) {
  model_.setSchema(std::move(schema));
  rebuild();
  showMessage(tr("%1 keys from the agent's schema").arg(model_.size()), false);
}

void ParamsPanel::setAgentConfig(const std::string& yaml) {
  if (auto e = model_.setAgentConfig(yaml)) {
    showMessage(QString::fromStdString(*e), true);
    return;
  }
  for (int r = 0; r < table_->rowCount(); ++r) updateRow(r);
  updateFilter();
  updateSummary();
}

int ParamsPanel::rowOf(const std::string& key) const {
  const auto i = model_.indexOf(key);
  return i ? static_cast<int>(*i) : -1;
}

void ParamsPanel::rebuild() {
  updating_ = true;
  table_->setRowCount(static_cast<int>(model_.size()));
  for (std::size_t i = 0; i < model_.size(); ++i) {
    const ParamSpec& s = model_.spec(i);
    const int r = static_cast<int>(i);
    auto fixed = [&](int column, const std::string& text) {
      auto* item = new QTableWidgetItem(QString::fromStdString(text));
      item->setFlags(item->flags() & ~Qt::ItemIsEditable);
      table_->setItem(r, column, item);
      return item;
    };
    fixed(kKey, s.key)->setToolTip(QString::fromStdString(s.description));
    table_->setItem(r, kValue, new QTableWidgetItem);
    fixed(kUnit, s.unit);
    fixed(kDefault, s.default_value);
    std::string range = s.range;
    if (range.rfind("must be ", 0) == 0) range = range.substr(8);
    if (!s.choices.empty()) {
      range.clear();
      for (const auto& c : s.choices) range += (range.empty() ? "" : " | ") + c;
    }
    fixed(kRange, range);
    fixed(kApplies, s.live.empty() ? "after restart" : "live (" + s.live + ")")
        ->setToolTip(s.live.empty()
                         ? tr("Takes effect when the agent is started with a file "
                              "that has it (--config): save one with Save file...")
                         : tr("Sent with %1 by Apply live").arg(QString::fromStdString(s.live)));
    fixed(kDescription, s.description);
  }
  updating_ = false;
  for (int r = 0; r < table_->rowCount(); ++r) updateRow(r);
  table_->resizeColumnsToContents();
  table_->setColumnWidth(kKey, std::min(table_->columnWidth(kKey), 330));
  table_->setColumnWidth(kDefault, std::min(table_->columnWidth(kDefault), 140));
  table_->setColumnWidth(kValue, std::max(110, std::min(table_->columnWidth(kValue), 160)));
  updateFilter();
  updateSummary();
}

void ParamsPanel::updateRow(int r) {
  const std::size_t i = static_cast<std::size_t>(r);
  if (i >= model_.size()) return;
  updating_ = true;
  QTableWidgetItem* value = table_->item(r, kValue);
  value->setText(QString::fromStdString(model_.value(i)));
  const auto edit = model_.editOf(i);
  const auto error = model_.errorOf(i);
  value->setBackground(error ? kError : edit ? kEdited : QBrush());
  QString tip;
  if (error) tip = QString::fromStdString(*error) + "\n";
  if (edit) {
    tip += tr("edited, not applied (the agent has %1)")
               .arg(QString::fromStdString(model_.agentValue(i)));
    if (model_.spec(i).live.empty()) tip += tr("; applies after restart");
  }
  value->setToolTip(tip.trimmed());
  // The difference from the defaults: key and value in bold.
  QFont f = table_->font();
  f.setBold(model_.differsFromDefault(i));
  table_->item(r, kKey)->setFont(f);
  value->setFont(f);
  updating_ = false;
}

void ParamsPanel::updateFilter() {
  const QString needle = filter_->text().trimmed();
  for (int r = 0; r < table_->rowCount(); ++r) {
    const std::size_t i = static_cast<std::size_t>(r);
    bool show = needle.isEmpty() ||
                table_->item(r, kKey)->text().contains(needle, Qt::CaseInsensitive) ||
                table_->item(r, kDescription)->text().contains(needle, Qt::CaseInsensitive);
    if (only_changed_->isChecked())
      show = show && (model_.differsFromDefault(i) || model_.editOf(i).has_value());
    table_->setRowHidden(r, !show);
  }
}

void ParamsPanel::updateSummary() {
  std::size_t differ = 0;
  for (std::size_t i = 0; i < model_.size(); ++i) differ += model_.differsFromDefault(i);
  const std::size_t pending = model_.edits().size();
  const std::size_t restart = model_.restartEdits().size();
  QString text = tr("%1 different from default").arg(differ);
  if (pending > 0)
    text += tr("; %1 edited: %2 live, %3 apply after restart")
                .arg(pending)
                .arg(pending - restart)
                .arg(restart);
  if (model_.invalidEdits() > 0) text += tr("; %1 invalid").arg(model_.invalidEdits());
  summary_->setText(text);
}

std::optional<std::string> ParamsPanel::editValue(const std::string& key, const std::string& text) {
  auto error = model_.edit(key, text);
  const int r = rowOf(key);
  if (r >= 0) updateRow(r);
  updateSummary();
  if (error)
    showMessage(QString::fromStdString(*error), true);
  else if (r >= 0 && model_.editOf(static_cast<std::size_t>(r)) &&
           model_.spec(static_cast<std::size_t>(r)).live.empty())
    showMessage(tr("%1: applies after restart (save a file and start the agent with --config)")
                    .arg(QString::fromStdString(key)),
                false);
  else
    showMessage({}, false);
  return error;
}

bool ParamsPanel::applyLive() {
  if (model_.invalidEdits() > 0) {
    showMessage(tr("not sent: fix the red values first"), true);
    return false;
  }
  const auto commands = model_.liveCommands();
  if (commands.empty()) {
    showMessage(tr("no live edits to send"), false);
    return false;
  }
  if (!confirmLargeGainSteps(confirm_, model_.largeGainEdits())) {
    showMessage(tr("not sent: a gain change of more than x2 was not confirmed"), true);
    return false;
  }
  int sent = 0;
  for (const auto& c : commands) sent += send_(c) != 0;
  if (sent == 0) {
    showMessage(tr("not sent: not connected"), true);
    return false;
  }
  // The edits stay marked until the agent's configuration has them (it is fetched again on
  // its configuration version change).
  showMessage(
      tr("sent %1 command(s); edits clear when the agent's configuration has them").arg(sent),
      false);
  return true;
}

void ParamsPanel::revertAll() {
  model_.revertAll();
  for (int r = 0; r < table_->rowCount(); ++r) updateRow(r);
  updateFilter();
  updateSummary();
  showMessage(tr("edits dropped"), false);
}

std::optional<std::string> ParamsPanel::saveFile(const QString& path, bool only_changed) {
  auto text = model_.toConfigFile(only_changed);
  if (!text) {
    showMessage(tr("not saved: %1").arg(QString::fromStdString(text.error())), true);
    return text.error();
  }
  std::ofstream f(path.toStdString());
  f << text.value();
  f.close();
  if (!f) {
    const std::string e = path.toStdString() + ": cannot be written";
    showMessage(QString::fromStdString(e), true);
    return e;
  }
  showMessage(tr("saved %1: pingpose-agent --config %1").arg(path), false);
  return std::nullopt;
}

std::optional<std::string> ParamsPanel::loadFile(const QString& path) {
  std::ifstream f(path.toStdString());
  if (!f) {
    const std::string e = path.toStdString() + ": cannot be read";
    showMessage(QString::fromStdString(e), true);
    return e;
  }
  std::ostringstream ss;
  ss << f.rdbuf();
  auto n = model_.loadConfigFile(ss.str());
  if (!n) {
    const std::string e = path.toStdString() + ": " + n.error();
    showMessage(QString::fromStdString(e), true);
    return e;
  }
  for (int r = 0; r < table_->rowCount(); ++r) updateRow(r);
  updateFilter();
  updateSummary();
  showMessage(tr("loaded %1: %2 value(s) differ from the agent's (not applied yet)")
                  .arg(path)
                  .arg(n.value()),
              false);
  return std::nullopt;
}

}  // namespace pingpose::gs::ui
