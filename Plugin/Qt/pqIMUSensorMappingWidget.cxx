// SPDX-License-Identifier: BSD-3-Clause
#include "pqIMUSensorMappingWidget.h"

#include "vtkIMUSkeleton.h"

#include "pqApplicationCore.h"
#include "pqPipelineSource.h"
#include "pqServerManagerModel.h"
#include "vtkPVArrayInformation.h"
#include "vtkSMDocumentation.h"
#include "vtkPVDataInformation.h"
#include "vtkPVDataSetAttributesInformation.h"
#include "vtkSMProperty.h"
#include "vtkSMPropertyHelper.h"
#include "vtkSMSourceProxy.h"

#include <QComboBox>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QMap>
#include <QRegularExpression>
#include <QTableWidget>
#include <QVBoxLayout>

namespace
{
const char* const kDefault = "(default)";
const char* const kNone = "(none)";

/// "segment=point" entries of a Mapping text (',', ';' or new lines; '#' comments).
QMap<QString, QString> parseEntries(const QString& text)
{
  QMap<QString, QString> out;
  for (QString line : text.split('\n'))
  {
    line = line.section('#', 0, 0);
    for (const QString& entry : line.split(QRegularExpression("[,;]")))
    {
      const int eq = entry.indexOf('=');
      if (eq > 0)
      {
        out[entry.left(eq).trimmed()] = entry.mid(eq + 1).trimmed();
      }
    }
  }
  return out;
}
}

pqIMUSensorMappingWidget::pqIMUSensorMappingWidget(
  vtkSMProxy* proxy, vtkSMProperty* property, QWidget* parent)
  : Superclass(proxy, parent)
{
  this->setShowLabel(false);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(new QLabel("Sensor of each segment", this));
  this->Table = new QTableWidget(vtkIMUSkeleton::GetNumberOfSegments(), 3, this);
  this->Table->setObjectName("SensorMapping");
  this->Table->setHorizontalHeaderLabels({ "Segment", "Sensor", "In use" });
  this->Table->verticalHeader()->hide();
  this->Table->setSelectionMode(QAbstractItemView::NoSelection);
  for (int s = 0; s < vtkIMUSkeleton::GetNumberOfSegments(); ++s)
  {
    const QString segment = QString::fromStdString(vtkIMUSkeleton::GetSegmentName(s));
    auto* name = new QTableWidgetItem(segment);
    name->setFlags(Qt::ItemIsEnabled);
    this->Table->setItem(s, 0, name);
    auto* combo = new QComboBox(this->Table);
    combo->setObjectName(segment);
    this->Table->setCellWidget(s, 1, combo);
    this->connect(combo, QOverload<int>::of(&QComboBox::currentIndexChanged), this,
      &pqIMUSensorMappingWidget::choiceChanged);
    auto* used = new QTableWidgetItem("");
    used->setFlags(Qt::ItemIsEnabled);
    this->Table->setItem(s, 2, used);
  }
  this->Table->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  const int height = this->Table->horizontalHeader()->height() +
    this->Table->rowCount() * this->Table->verticalHeader()->defaultSectionSize() + 4;
  this->Table->setMinimumHeight(height);
  this->Table->setMaximumHeight(height);
  layout->addWidget(this->Table);
  this->Text = new QLineEdit(this);
  this->Text->setObjectName("MappingText");
  this->Text->setPlaceholderText("segment=point entries, e.g. pelvis=lower_back,thigh_left=imu7");
  this->Text->setToolTip(
    property->GetDocumentation() ? property->GetDocumentation()->GetDescription() : "");
  layout->addWidget(this->Text);
  this->addPropertyLink(this->Text, "text", SIGNAL(textChanged(const QString&)), property);
  this->connect(this->Text, &QLineEdit::textChanged, this, &pqIMUSensorMappingWidget::textChanged);

  pqServerManagerModel* model = pqApplicationCore::instance()->getServerManagerModel();
  if (auto* source = model->findItem<pqPipelineSource*>(proxy))
  {
    this->connect(source, QOverload<pqPipelineSource*>::of(&pqPipelineSource::dataUpdated), this,
      &pqIMUSensorMappingWidget::refresh);
  }
  this->refresh();
}

QStringList pqIMUSensorMappingWidget::inputPoints() const
{
  QStringList points;
  vtkSMPropertyHelper input(this->proxy(), "Input", /*quiet=*/true);
  auto* upstream = vtkSMSourceProxy::SafeDownCast(input.GetAsProxy());
  vtkPVDataInformation* info =
    upstream ? upstream->GetDataInformation(input.GetOutputPort()) : nullptr;
  vtkPVDataSetAttributesInformation* columns = info ? info->GetRowDataInformation() : nullptr;
  for (int i = 0; columns && i < columns->GetNumberOfArrays(); ++i)
  {
    const QString name = columns->GetArrayInformation(i)->GetName();
    if (name.endsWith("_ORNT") && name.size() > 5)
    {
      points << name.left(name.size() - 5);
    }
  }
  return points;
}

void pqIMUSensorMappingWidget::refresh()
{
  this->Updating = true;
  const QStringList points = this->inputPoints();
  const QMap<QString, QString> entries = parseEntries(this->Text->text());
  auto* source = vtkSMSourceProxy::SafeDownCast(this->proxy());
  vtkPVDataInformation* info =
    source && source->GetNumberOfOutputPorts() > 1 ? source->GetDataInformation(1) : nullptr;
  vtkPVArrayInformation* used =
    info ? info->GetFieldDataInformation()->GetArrayInformation("MappingUsed") : nullptr;
  const QMap<QString, QString> inUse = used && used->GetNumberOfStringValues() > 0
    ? parseEntries(used->GetStringValue(0))
    : QMap<QString, QString>();
  for (int s = 0; s < this->Table->rowCount(); ++s)
  {
    const QString segment = this->Table->item(s, 0)->text();
    auto* combo = qobject_cast<QComboBox*>(this->Table->cellWidget(s, 1));
    combo->clear();
    combo->addItem(kDefault);
    combo->addItems(points);
    combo->addItem(kNone);
    if (entries.contains(segment))
    {
      const QString chosen = entries[segment].isEmpty() ? QString(kNone) : entries[segment];
      if (combo->findText(chosen) < 0)
      {
        combo->insertItem(combo->count() - 1, chosen); // a point the input does not have (yet)
      }
      combo->setCurrentText(chosen);
    }
    this->Table->item(s, 2)->setText(
      !used ? QString("(after Apply)") : inUse.value(segment, QString(kNone)));
  }
  this->Updating = false;
}

void pqIMUSensorMappingWidget::textChanged()
{
  if (!this->Updating)
  {
    this->refresh();
  }
}

void pqIMUSensorMappingWidget::choiceChanged()
{
  if (this->Updating)
  {
    return;
  }
  // The table's choices over the text's entries for segments the table does not list
  // (aliases such as "upper_leg_left=..." stay as typed).
  QMap<QString, QString> entries = parseEntries(this->Text->text());
  for (int s = 0; s < this->Table->rowCount(); ++s)
  {
    const QString segment = this->Table->item(s, 0)->text();
    const QString choice = qobject_cast<QComboBox*>(this->Table->cellWidget(s, 1))->currentText();
    if (choice == kDefault)
    {
      entries.remove(segment);
    }
    else
    {
      entries[segment] = choice == kNone ? QString() : choice;
    }
  }
  QStringList parts;
  for (auto it = entries.cbegin(); it != entries.cend(); ++it)
  {
    parts << it.key() + "=" + it.value();
  }
  this->Updating = true;
  this->Text->setText(parts.join(","));
  this->Updating = false;
}
