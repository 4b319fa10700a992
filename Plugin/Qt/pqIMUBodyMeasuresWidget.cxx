// SPDX-License-Identifier: BSD-3-Clause
#include "pqIMUBodyMeasuresWidget.h"

#include "pqActiveObjects.h"
#include "pqApplicationCore.h"
#include "pqFileChooserWidget.h"
#include "pqPipelineSource.h"
#include "pqServerManagerModel.h"
#include "vtkPVArrayInformation.h"
#include "vtkSMDocumentation.h"
#include "vtkPVDataInformation.h"
#include "vtkPVDataSetAttributesInformation.h"
#include "vtkSMDoubleRangeDomain.h"
#include "vtkSMPropertyGroup.h"
#include "vtkSMSourceProxy.h"
#include "vtkSMStringVectorProperty.h"

#include <QDoubleSpinBox>
#include <QHeaderView>
#include <QLineEdit>
#include <QTableWidget>
#include <QVBoxLayout>

pqIMUBodyMeasuresWidget::pqIMUBodyMeasuresWidget(
  vtkSMProxy* proxy, vtkSMPropertyGroup* group, QWidget* parent)
  : Superclass(proxy, parent)
{
  this->setShowLabel(false);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  this->Table = new QTableWidget(0, 3, this);
  this->Table->setObjectName("BodyMeasures");
  this->Table->setHorizontalHeaderLabels({ "Measure", "Value (m)", "In use (m)" });
  this->Table->verticalHeader()->hide();
  this->Table->horizontalHeader()->setSectionResizeMode(0, QHeaderView::Stretch);
  this->Table->setSelectionMode(QAbstractItemView::NoSelection);
  pqFileChooserWidget* chooser = nullptr;
  int chooserRow = -1;
  for (unsigned int i = 0; i < group->GetNumberOfProperties(); ++i)
  {
    vtkSMProperty* property = group->GetProperty(i);
    const char* name = group->GetPropertyName(i);
    if (!property || !name)
    {
      continue;
    }
    const int row = this->Table->rowCount();
    this->Table->insertRow(row);
    auto* label = new QTableWidgetItem(property->GetXMLLabel());
    label->setFlags(Qt::ItemIsEnabled);
    label->setToolTip(
      property->GetDocumentation() ? property->GetDocumentation()->GetDescription() : "");
    this->Table->setItem(row, 0, label);
    if (vtkSMStringVectorProperty::SafeDownCast(property))
    {
      // The subject file (JSON of the measures): ParaView's file chooser across the value
      // columns; its values show in the lengths' "In use" column.
      chooser = new pqFileChooserWidget(this->Table);
      chooserRow = row;
      chooser->setObjectName(name);
      chooser->setServer(pqActiveObjects::instance().activeServer());
      chooser->setForceSingleFile(true);
      chooser->setExtension("Subject measurements (*.json);;All files (*)");
      chooser->setTitle(property->GetXMLLabel());
      if (auto* path = chooser->findChild<QLineEdit*>())
      {
        path->setObjectName("Path");
        path->setPlaceholderText("(none: the lengths below)");
      }
      this->addPropertyLink(
        chooser, "singleFilename", SIGNAL(filenameChanged(const QString&)), property);
      continue;
    }
    auto* spin = new QDoubleSpinBox(this->Table);
    spin->setObjectName(name);
    spin->setDecimals(3);
    spin->setSingleStep(0.01);
    double lo = 0.0, hi = 3.0;
    if (auto* range = property->FindDomain<vtkSMDoubleRangeDomain>())
    {
      int ok = 0;
      lo = range->GetMinimum(0, ok);
      lo = ok ? lo : 0.0;
      hi = range->GetMaximum(0, ok);
      hi = ok ? hi : 3.0;
    }
    spin->setRange(lo, hi);
    if (lo == 0.0)
    {
      // 0 means "Winter's fraction of the body height", not a zero length.
      spin->setSpecialValueText("from height");
    }
    this->Table->setCellWidget(row, 1, spin);
    this->addPropertyLink(spin, "value", SIGNAL(valueChanged(double)), property);
    auto* used = new QTableWidgetItem("");
    used->setFlags(Qt::ItemIsEnabled);
    used->setToolTip("The value the skeleton used at its last update (press Apply to update).");
    this->Table->setItem(row, 2, used);
    this->Lengths.push_back(qMakePair(row, QString(name)));
  }
  this->Table->resizeColumnsToContents();
  this->Table->horizontalHeader()->setSectionResizeMode(0, QHeaderView::Stretch);
  if (chooser)
  {
    // Placed once the columns are sized by the lengths (the chooser's wide size hint would
    // squeeze the measures' names).
    this->Table->setCellWidget(chooserRow, 1, chooser);
    this->Table->setSpan(chooserRow, 1, 1, 2);
  }
  const int height = this->Table->horizontalHeader()->height() +
    this->Table->rowCount() * this->Table->verticalHeader()->defaultSectionSize() + 4;
  this->Table->setMinimumHeight(height);
  this->Table->setMaximumHeight(height);
  layout->addWidget(this->Table);

  pqServerManagerModel* model = pqApplicationCore::instance()->getServerManagerModel();
  if (auto* source = model->findItem<pqPipelineSource*>(proxy))
  {
    this->connect(source, QOverload<pqPipelineSource*>::of(&pqPipelineSource::dataUpdated), this,
      &pqIMUBodyMeasuresWidget::showValuesInUse);
  }
  this->showValuesInUse();
}

void pqIMUBodyMeasuresWidget::showValuesInUse()
{
  auto* source = vtkSMSourceProxy::SafeDownCast(this->proxy());
  vtkPVDataInformation* info =
    source && source->GetNumberOfOutputPorts() > 1 ? source->GetDataInformation(1) : nullptr;
  vtkPVDataSetAttributesInformation* fields = info ? info->GetFieldDataInformation() : nullptr;
  for (const auto& length : this->Lengths)
  {
    const int row = length.first;
    vtkPVArrayInformation* used =
      fields ? fields->GetArrayInformation((length.second + "Used").toUtf8().constData()) : nullptr;
    this->Table->item(row, 2)->setText(
      used ? QString::number(used->GetComponentRange(0)[0], 'f', 3) : QString("(after Apply)"));
  }
}
