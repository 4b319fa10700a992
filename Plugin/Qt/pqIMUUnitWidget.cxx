// SPDX-License-Identifier: BSD-3-Clause
#include "pqIMUUnitWidget.h"

#include "pqApplicationCore.h"
#include "pqDoubleVectorPropertyWidget.h"
#include "pqPipelineSource.h"
#include "pqServerManagerModel.h"
#include "vtkPVArrayInformation.h"
#include "vtkPVDataInformation.h"
#include "vtkPVDataSetAttributesInformation.h"
#include "vtkSMSourceProxy.h"
#include "vtkPVXMLElement.h"
#include "vtkSMProperty.h"

#include <QCoreApplication>
#include <QHBoxLayout>
#include <QShowEvent>
#include <QLabel>

QString pqIMUUnitWidget::unitOf(vtkSMProperty* property)
{
  vtkPVXMLElement* hints = property ? property->GetHints() : nullptr;
  vtkPVXMLElement* unit = hints ? hints->FindNestedElementByName("Unit") : nullptr;
  if (!unit || !unit->GetAttribute("text"))
  {
    return QString();
  }
  QString text = QString::fromUtf8(unit->GetAttribute("text"));
  text.replace("deg", QString::fromUtf8("\u00b0"))
    .replace("uT", QString::fromUtf8("\u00b5T"))
    .replace("^2", QString::fromUtf8("\u00b2"))
    .replace("sqrt", QString::fromUtf8("\u221a"));
  return text;
}

pqIMUUnitWidget::pqIMUUnitWidget(vtkSMProxy* proxy, vtkSMProperty* property, QWidget* parent)
  : Superclass(proxy, parent)
{
  auto* layout = new QHBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  this->Editor = new pqDoubleVectorPropertyWidget(property, proxy, this);
  this->Editor->setObjectName("Editor");
  layout->addWidget(this->Editor, 1);
  this->Unit = new QLabel(pqIMUUnitWidget::unitOf(property), this);
  this->Unit->setObjectName("Unit");
  layout->addWidget(this->Unit);
  this->Label = QCoreApplication::translate("ServerManagerXML", property->GetXMLLabel());
  this->Name = proxy->GetPropertyName(property);
  // A property whose default derives from the data (0 = from the table, 0 0 = detected) names
  // the output field data of the value in use: <Unit text=".." used="ReferenceWindowUsed"
  // port="1"/>.
  vtkPVXMLElement* hints = property->GetHints();
  vtkPVXMLElement* hint = hints ? hints->FindNestedElementByName("Unit") : nullptr;
  if (hint && hint->GetAttribute("used"))
  {
    this->UsedArray = hint->GetAttribute("used");
    int port = 0;
    hint->GetScalarAttribute("port", &port);
    this->UsedPort = port;
    this->InUse = new QLabel(this);
    this->InUse->setObjectName("InUse");
    this->InUse->setToolTip("The value in use at the last update (press Apply to update).");
    layout->addWidget(this->InUse);
    pqServerManagerModel* model = pqApplicationCore::instance()->getServerManagerModel();
    if (auto* source = model->findItem<pqPipelineSource*>(proxy))
    {
      this->connect(source, QOverload<pqPipelineSource*>::of(&pqPipelineSource::dataUpdated), this,
        &pqIMUUnitWidget::showInUse);
    }
    this->showInUse();
  }
  this->connect(
    this->Editor, &pqPropertyWidget::changeAvailable, this, &pqPropertyWidget::changeAvailable);
  this->connect(
    this->Editor, &pqPropertyWidget::changeFinished, this, &pqPropertyWidget::changeFinished);
  this->connect(
    this->Editor, &pqPropertyWidget::restartRequired, this, &pqPropertyWidget::restartRequired);
}

void pqIMUUnitWidget::apply()
{
  this->Editor->apply();
  this->Superclass::apply();
}

void pqIMUUnitWidget::reset()
{
  this->Editor->reset();
  this->Superclass::reset();
}

void pqIMUUnitWidget::select()
{
  this->Editor->select();
  this->Superclass::select();
}

void pqIMUUnitWidget::deselect()
{
  this->Editor->deselect();
  this->Superclass::deselect();
}

void pqIMUUnitWidget::updateWidget(bool showingAdvancedProperties)
{
  this->Editor->updateWidget(showingAdvancedProperties);
  this->Superclass::updateWidget(showingAdvancedProperties);
}

void pqIMUUnitWidget::showInUse()
{
  auto* source = vtkSMSourceProxy::SafeDownCast(this->proxy());
  vtkPVDataInformation* info =
    source && this->UsedPort < static_cast<int>(source->GetNumberOfOutputPorts())
    ? source->GetDataInformation(this->UsedPort)
    : nullptr;
  vtkPVArrayInformation* used = info
    ? info->GetFieldDataInformation()->GetArrayInformation(this->UsedArray.toUtf8().constData())
    : nullptr;
  if (!used)
  {
    this->InUse->setText("");
    return;
  }
  QStringList values;
  for (int c = 0; c < used->GetNumberOfComponents(); ++c)
  {
    values << QString::number(used->GetComponentRange(c)[0], 'g', 4);
  }
  this->InUse->setText(QString("in use: %1").arg(values.join(", ")));
}

void pqIMUUnitWidget::showEvent(QShowEvent* event)
{
  this->Superclass::showEvent(event);
  if (this->LabelDone || !this->parentWidget())
  {
    return;
  }
  // The panel's label of this property (made by pqProxyWidget beside this widget) gets the unit,
  // "Cutoff Frequency (Hz)", where a narrow panel would scroll the unit after the editor out of
  // sight. Only the text on screen changes; without such a label the unit stays after the editor.
  for (QLabel* label : this->parentWidget()->findChildren<QLabel*>())
  {
    // pqProxyWidget's labels are rich text: "<p>Cutoff Frequency</p>".
    const QString text = label->text();
    const bool paragraph = text == "<p>" + this->Label + "</p>";
    if (!this->isAncestorOf(label) && (paragraph || text == this->Label))
    {
      const QString withUnit = QString("%1 (%2)").arg(this->Label, this->Unit->text());
      label->setText(paragraph ? "<p>" + withUnit + "</p>" : withUnit);
      label->setObjectName(this->Name + "Label"); // found by tests (QtTesting) and styles
      this->Unit->hide();
      break;
    }
  }
  this->LabelDone = true;
}
