// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   pqIMUBodyMeasuresWidget
 * @brief   IMUSkeleton's "Body" properties as one table: measure, value (m), value in use (m).
 *
 * The first row is the subject file (a JSON of the measures, ParaView's file chooser); its
 * values replace the lengths and show in their "In use" column.
 * A length left at 0 takes Winter's fraction of the body height; its field reads "from height"
 * instead of a bare 0, and the third column shows the length the skeleton used at its last
 * update (the joint-angle table's "<Property>Used" field data, which includes a subject file's
 * values). The values are the proxy's properties (pqPropertyWidget links): Apply, Reset, undo
 * and Python see the same properties as without this widget. A property-group widget
 * (panel_widget="imu_body_measures" in Filters/IMUSkeleton.xml).
 */
#ifndef pqIMUBodyMeasuresWidget_h
#define pqIMUBodyMeasuresWidget_h

#include "pqPropertyWidget.h"

#include <QPair>
#include <QPointer>
#include <QVector>

class QLabel;
class QTableWidget;
class vtkSMPropertyGroup;

class pqIMUBodyMeasuresWidget : public pqPropertyWidget
{
  Q_OBJECT
  typedef pqPropertyWidget Superclass;

public:
  pqIMUBodyMeasuresWidget(vtkSMProxy* proxy, vtkSMPropertyGroup* group, QWidget* parent = nullptr);
  ~pqIMUBodyMeasuresWidget() override = default;

private Q_SLOTS:
  /// The "in use" column from the skeleton's last output.
  void showValuesInUse();

private:
  Q_DISABLE_COPY(pqIMUBodyMeasuresWidget)
  QTableWidget* Table;
  QVector<QPair<int, QString>> Lengths; ///< each length's row and property
};

#endif
