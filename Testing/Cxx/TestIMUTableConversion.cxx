// SPDX-License-Identifier: BSD-3-Clause
// The contract mapping imu::SignalTable <-> vtkTable keeps every value, name,
// component name, unit and metadata entry (checked against the values typed here).
#include "vtkIMUTableConversion.h"

#include "imu/base/SignalTable.h"

#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkNew.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>

namespace
{
int failures = 0;
int checks = 0;
void Check(bool ok, const char* what)
{
  ++checks;
  if (!ok)
  {
    ++failures;
    std::cerr << "FAIL: " << what << "\n";
  }
}
}

int TestIMUTableConversion(int, char*[])
{
  imu::SignalTable t;
  t.time = { 0.0, 1.0 / 60.0, 2.0 / 60.0 };
  t.samplingFrequency = 60.0;
  t.metadata["TrackingSystemName"] = "test system";
  t.missingPerChannel["pelvis_GYRO_y"] = 1;
  auto& g = t.addSignal("pelvis", "GYRO", "rad/s", imu::contractComponents("GYRO", 3));
  g.values = { 0.1, 0.2, 0.3, 0.4, std::numeric_limits<double>::quiet_NaN(), 0.6, 0.7, 0.8, 0.9 };
  auto& q = t.addSignal("upper_arm_left", "ORNT", "n/a", imu::contractComponents("ORNT", 4));
  q.values = { 1, 0, 0, 0, 0.5, 0.5, 0.5, 0.5, 0, 1, 0, 0 };

  vtkNew<vtkTable> table;
  vtkIMUTableConversion::ToVTK(t, table);
  Check(table->GetNumberOfRows() == 3, "3 rows");
  Check(table->GetNumberOfColumns() == 3, "time + 2 signals");
  auto* gyro = vtkDoubleArray::SafeDownCast(table->GetColumnByName("pelvis_GYRO"));
  Check(gyro && gyro->GetNumberOfComponents() == 3, "pelvis_GYRO has 3 components");
  Check(gyro && gyro->GetValue(5) == 0.6, "pelvis_GYRO value row 1 z");
  Check(gyro && std::isnan(gyro->GetValue(4)), "NaN kept");
  auto* ornt = vtkDoubleArray::SafeDownCast(table->GetColumnByName("upper_arm_left_ORNT"));
  Check(ornt && ornt->GetNumberOfComponents() == 4, "ORNT has 4 components");
  Check(ornt && std::strcmp(ornt->GetComponentName(0), "w") == 0, "ORNT component 0 is w");
  Check(
    vtkIMUTableConversion::GetSamplingFrequency(table->GetFieldData()) == 60.0, "fs in field data");
  auto* sys =
    vtkStringArray::SafeDownCast(table->GetFieldData()->GetAbstractArray("TrackingSystemName"));
  Check(sys && sys->GetValue(0) == "test system", "metadata in field data");

  imu::SignalTable back;
  std::string error;
  Check(vtkIMUTableConversion::FromVTK(table, back, error), "FromVTK succeeds");
  Check(back.time == t.time, "time round trip");
  Check(back.signals.size() == 2, "two signals back");
  const imu::Signal* bg = back.find("pelvis_GYRO");
  Check(
    bg && bg->unit == "rad/s" && bg->point == "pelvis" && bg->type == "GYRO", "name/unit split");
  Check(bg && std::memcmp(bg->values.data(), g.values.data(), 9 * sizeof(double)) == 0,
    "bit-identical values");
  Check(back.metadata.at("TrackingSystemName") == "test system", "metadata back");
  Check(back.missingPerChannel.at("pelvis_GYRO_y") == 1, "missing counts back");

  std::string p, ty;
  Check(vtkIMUTableConversion::SplitName("lower_leg_right_ACCEL", p, ty) &&
      p == "lower_leg_right" && ty == "ACCEL",
    "split of a multi-underscore name");
  Check(!vtkIMUTableConversion::SplitName("time", p, ty), "time is not a signal name");

  vtkNew<vtkTable> notime;
  Check(!vtkIMUTableConversion::FromVTK(notime, back, error) && !error.empty(),
    "no time column is an error");

  std::cout << "TestIMUTableConversion: " << (checks - failures) << " passed, " << failures
            << " failed\n";
  return failures ? EXIT_FAILURE : EXIT_SUCCESS;
}
