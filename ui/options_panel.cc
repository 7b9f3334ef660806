#include "ui/options_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QLabel>
#include <QLineEdit>
#include <QSettings>
#include <QSpinBox>
#include <algorithm>
#include <climits>

namespace fringe::ui {

using pipeline::OptionSpec;
using pipeline::OptionType;

OptionsPanel::OptionsPanel(const std::vector<std::string>& shown_elsewhere, QWidget* parent) : QWidget(parent) {
  auto* form = new QFormLayout(this);
  form->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
  std::string group;
  for (const OptionSpec& o : pipeline::ScanOptionSchema()) {
    if (std::find(shown_elsewhere.begin(), shown_elsewhere.end(), o.name) != shown_elsewhere.end()) continue;
    if (o.group != group) {
      group = o.group;
      auto* head = new QLabel("<b>" + QString::fromStdString(group) + "</b>");
      form->addRow(head);
    }
    QWidget* w = nullptr;
    const QString tip = QString::fromStdString(o.name + ": " + o.LongHelp());
    switch (o.type) {
      case OptionType::kBool: {
        auto* c = new QCheckBox;
        connect(c, &QCheckBox::toggled, this, [this] { if (!updating_) emit changed(); });
        w = c;
        break;
      }
      case OptionType::kInt: {
        auto* s = new QSpinBox;
        s->setRange(static_cast<int>(std::max<double>(o.min, INT_MIN)), static_cast<int>(std::min<double>(o.max, INT_MAX)));
        if (!o.unit.empty()) s->setSuffix(" " + QString::fromStdString(o.unit));
        connect(s, QOverload<int>::of(&QSpinBox::valueChanged), this, [this] { if (!updating_) emit changed(); });
        w = s;
        break;
      }
      case OptionType::kDouble: {
        auto* s = new QDoubleSpinBox;
        s->setDecimals(6);
        s->setRange(o.min, o.max);
        if (!o.unit.empty()) s->setSuffix(" " + QString::fromStdString(o.unit));
        // The C locale: a decimal point whatever the desktop's language, as the schema's text.
        s->setLocale(QLocale::c());
        connect(s, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, [this] { if (!updating_) emit changed(); });
        w = s;
        break;
      }
      case OptionType::kChoice: {
        auto* c = new QComboBox;
        for (const auto& x : o.choices) c->addItem(QString::fromStdString(x));
        connect(c, &QComboBox::currentTextChanged, this, [this] { if (!updating_) emit changed(); });
        w = c;
        break;
      }
      case OptionType::kText: {
        auto* e = new QLineEdit;
        e->setPlaceholderText(QString::fromStdString(o.help));
        connect(e, &QLineEdit::editingFinished, this, [this] { if (!updating_) emit changed(); });
        w = e;
        break;
      }
    }
    w->setObjectName(QString::fromStdString(o.name));
    w->setToolTip(tip);
    auto* label = new QLabel(QString::fromStdString(o.label));
    label->setToolTip(tip);
    form->addRow(label, w);
    specs_.push_back(&o);
    editors_[o.name] = w;
  }
  setSettings({});
}

std::string OptionsPanel::Text(const OptionSpec& o) const {
  QWidget* w = editors_.at(o.name);
  switch (o.type) {
    case OptionType::kBool: return static_cast<QCheckBox*>(w)->isChecked() ? "true" : "false";
    case OptionType::kInt: return std::to_string(static_cast<QSpinBox*>(w)->value());
    case OptionType::kDouble: return QString::number(static_cast<QDoubleSpinBox*>(w)->value(), 'g', 15).toStdString();
    case OptionType::kChoice: return static_cast<QComboBox*>(w)->currentText().toStdString();
    case OptionType::kText: return static_cast<QLineEdit*>(w)->text().trimmed().toStdString();
  }
  return {};
}

void OptionsPanel::Show(const OptionSpec& o, const std::string& text) {
  QWidget* w = editors_.at(o.name);
  const QString t = QString::fromStdString(text);
  switch (o.type) {
    case OptionType::kBool: static_cast<QCheckBox*>(w)->setChecked(text == "true"); break;
    case OptionType::kInt: static_cast<QSpinBox*>(w)->setValue(t.toInt()); break;
    case OptionType::kDouble: static_cast<QDoubleSpinBox*>(w)->setValue(t.toDouble()); break;
    case OptionType::kChoice: static_cast<QComboBox*>(w)->setCurrentText(t); break;
    case OptionType::kText: static_cast<QLineEdit*>(w)->setText(t); break;
  }
}

pipeline::ScanSettings OptionsPanel::settings(pipeline::ScanSettings base) const {
  // An editor's text the schema refuses (a half-typed window) leaves that option as in `base`.
  for (const OptionSpec* o : specs_) (void)pipeline::SetOption(o->name, Text(*o), &base);
  return base;
}

void OptionsPanel::setSettings(const pipeline::ScanSettings& s) {
  updating_ = true;
  for (const OptionSpec* o : specs_) Show(*o, o->get(s));
  updating_ = false;
  emit changed();
}

std::vector<std::string> OptionsPanel::optionNames() const {
  std::vector<std::string> out;
  for (const OptionSpec* o : specs_) out.push_back(o->name);
  return out;
}

QWidget* OptionsPanel::editor(const std::string& name) const {
  auto it = editors_.find(name);
  return it == editors_.end() ? nullptr : it->second;
}

void OptionsPanel::saveSettings(QSettings& s) const {
  for (const OptionSpec* o : specs_) s.setValue(QString::fromStdString("options/" + o->name), QString::fromStdString(Text(*o)));
}

void OptionsPanel::restoreSettings(const QSettings& s) {
  pipeline::ScanSettings v;
  for (const OptionSpec* o : specs_) {
    const QString key = QString::fromStdString("options/" + o->name);
    if (s.contains(key)) (void)pipeline::SetOption(o->name, s.value(key).toString().toStdString(), &v);
  }
  setSettings(v);
}

}  // namespace fringe::ui
