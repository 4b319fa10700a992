// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   pqIMUUnitWidget
 * @brief   A number property's usual editor with its unit after it ("0.5 [s]", "2000 [°/s]").
 *
 * ParaView 5.11 builds the Python name of a property from its label, so a unit in the label
 * would rename the scripting API (FullScale would become "GyroFullScaledegs"). The unit is
 * therefore a hint, `<Hints><Unit text="deg/s"/></Hints>`, and this widget (panel_widget=
 * "imu_unit") shows ParaView's own double-vector editor (slider, line edit, range) with the
 * unit beside it; the label, the Python name and the property's behaviour are unchanged.
 * Text units are written with ASCII ("deg", "uT", "m/s^2") in the XML and shown with their
 * symbols ("°", "µT", "m/s²"). Where a default derives from the data (a rate 0 = from the table,
 * a window 0 0 = detected), the hint names the output field data of the value in use
 * (`used="ReferenceWindowUsed" port="1"`) and the widget shows it after each update.
 */
#ifndef pqIMUUnitWidget_h
#define pqIMUUnitWidget_h

#include "pqPropertyWidget.h"

class pqIMUUnitWidget : public pqPropertyWidget
{
  Q_OBJECT
  typedef pqPropertyWidget Superclass;

public:
  pqIMUUnitWidget(vtkSMProxy* proxy, vtkSMProperty* property, QWidget* parent = nullptr);
  ~pqIMUUnitWidget() override = default;

  void apply() override;
  void reset() override;
  void select() override;
  void deselect() override;
  void updateWidget(bool showingAdvancedProperties) override;

  /// The unit hint of a property as shown ("deg/s" -> "°/s"), empty without one.
  static QString unitOf(vtkSMProperty* property);

protected:
  void showEvent(QShowEvent* event) override;

private Q_SLOTS:
  /// The value in use from the output's field data (hint attribute "used").
  void showInUse();

private:
  Q_DISABLE_COPY(pqIMUUnitWidget)
  pqPropertyWidget* Editor;
  class QLabel* InUse = nullptr;
  class QLabel* Unit = nullptr;
  QString Label;
  QString Name;
  bool LabelDone = false;
  QString UsedArray;
  int UsedPort = 0;
};

#endif
