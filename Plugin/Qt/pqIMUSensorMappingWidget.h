// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   pqIMUSensorMappingWidget
 * @brief   IMUSkeleton's Mapping as a table: each segment, the sensor it takes, the sensor in use.
 *
 * The sensor column offers the input's tracked points (its `<point>_ORNT` columns), "(default)"
 * (the skeleton's own matching by name) and "(none)"; the choices are written to the Mapping
 * text ("segment=point" entries, "segment=" for none), which stays editable below the table
 * for aliases and hand-written entries. The third column is the mapping the skeleton used at
 * its last update (its "MappingUsed" field data). Linked to the property like any widget
 * (Apply, Reset, undo, Python). panel_widget="imu_sensor_mapping" in Filters/IMUSkeleton.xml.
 */
#ifndef pqIMUSensorMappingWidget_h
#define pqIMUSensorMappingWidget_h

#include "pqPropertyWidget.h"

#include <QStringList>

class QLineEdit;
class QTableWidget;

class pqIMUSensorMappingWidget : public pqPropertyWidget
{
  Q_OBJECT
  typedef pqPropertyWidget Superclass;

public:
  pqIMUSensorMappingWidget(vtkSMProxy* proxy, vtkSMProperty* property, QWidget* parent = nullptr);
  ~pqIMUSensorMappingWidget() override = default;

private Q_SLOTS:
  void textChanged();
  void choiceChanged();
  void refresh();

private:
  Q_DISABLE_COPY(pqIMUSensorMappingWidget)
  /// The input's tracked points (`<point>_ORNT` columns).
  QStringList inputPoints() const;
  QTableWidget* Table;
  QLineEdit* Text;
  bool Updating = false;
};

#endif
