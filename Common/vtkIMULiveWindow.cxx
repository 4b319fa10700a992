// SPDX-License-Identifier: BSD-3-Clause
#include "vtkIMULiveWindow.h"

#include "vtkIMUTableConversion.h"

#include "imu/base/LiveFields.h"

#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkTable.h>

#include <algorithm>

vtkIMULiveWindow::Input vtkIMULiveWindow::Read(vtkTable* table)
{
  if (!table)
  {
    return Input::Recorded;
  }
  if (vtkIMUTableConversion::IsIdleLiveTable(table))
  {
    return Input::Idle;
  }
  vtkFieldData* fd = table->GetFieldData();
  auto field = [fd](const char* name) { return vtkIMUTableConversion::FieldString(fd, name); };
  if (!imu::stream::liveWindowFromFields(field(imu::livefield::Stream),
        field(imu::livefield::SessionId), field(imu::livefield::FirstSample),
        field(imu::livefield::SessionSamples), static_cast<std::size_t>(table->GetNumberOfRows()),
        this->W))
  {
    return Input::Recorded;
  }
  imu::stream::applyFinalSamples(field(imu::livefield::FinalSamples), this->W);
  return Input::Live;
}

imu::stream::UpdatePlan vtkIMULiveWindow::Plan(
  const std::string& configKey, const double* time) const
{
  return this->T.plan(this->W, configKey, time);
}

void vtkIMULiveWindow::Commit(
  const std::string& configKey, std::size_t finalRows, const double* time)
{
  this->T.commit(this->W, configKey, finalRows, time);
}

void vtkIMULiveWindow::Clear()
{
  this->T.clear();
}

void vtkIMULiveWindow::CopyCachedRows(
  const imu::stream::UpdatePlan& plan, vtkDoubleArray* previous, vtkDoubleArray* out)
{
  if (plan.cachedRows == 0 || !previous || !out)
  {
    return;
  }
  const std::size_t nc = static_cast<std::size_t>(out->GetNumberOfComponents());
  const double* cached = previous->GetPointer(0);
  std::copy(cached + plan.cacheOffset * nc, cached + (plan.cacheOffset + plan.cachedRows) * nc,
    out->GetPointer(0));
}

void vtkIMULiveWindow::WriteProgress(
  vtkFieldData* fd, std::size_t processedRows, std::size_t finalRows) const
{
  vtkIMUTableConversion::SetFieldString(
    fd, imu::livefield::ProcessedSamples, std::to_string(processedRows));
  vtkIMUTableConversion::SetFieldString(fd, imu::livefield::FinalSamples,
    std::to_string(this->W.firstSample + static_cast<long long>(finalRows)));
}
