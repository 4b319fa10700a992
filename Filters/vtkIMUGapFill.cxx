// SPDX-License-Identifier: BSD-3-Clause
#include "vtkIMUGapFill.h"

#include "vtkIMUTableConversion.h"

#include "imu/base/SignalTable.h"
#include "imu/optical/GapFill.h"

#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkTable.h"

#include <exception>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkIMUGapFill);

namespace
{
std::vector<std::vector<std::string>> ParseClusters(const std::string& text)
{
  std::vector<std::vector<std::string>> out(1);
  std::string word;
  auto flushWord = [&]()
  {
    if (!word.empty())
    {
      out.back().push_back(word);
      word.clear();
    }
  };
  for (char c : text)
  {
    if (c == ';' || c == '\n' || c == '\r')
    {
      flushWord();
      if (!out.back().empty())
      {
        out.emplace_back();
      }
    }
    else if (c == ' ' || c == ',' || c == '\t')
    {
      flushWord();
    }
    else
    {
      word += c;
    }
  }
  flushWord();
  if (out.back().empty())
  {
    out.pop_back();
  }
  return out;
}
} // namespace

vtkIMUGapFill::vtkIMUGapFill() = default;
vtkIMUGapFill::~vtkIMUGapFill() = default;

void vtkIMUGapFill::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "MaximumGap: " << this->MaximumGap << "\n";
  os << indent << "Spline: " << this->Spline << "\n";
  os << indent << "RigidBody: " << this->RigidBody << "\n";
  os << indent << "SplineSupport: " << this->SplineSupport << "\n";
  os << indent << "Clusters: " << this->Clusters << "\n";
}

int vtkIMUGapFill::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkTable* input = vtkTable::GetData(inputVector[0], 0);
  vtkTable* output = vtkTable::GetData(outputVector, 0);
  output->Initialize();
  if (!input)
  {
    vtkErrorMacro("No input table.");
    return 0;
  }
  imu::SignalTable in;
  std::string error;
  if (!vtkIMUTableConversion::FromVTK(input, in, error))
  {
    vtkErrorMacro(<< error);
    return 0;
  }
  imu::optical::GapFillOptions o;
  o.maxGapSeconds = this->MaximumGap;
  o.spline = this->Spline;
  o.rigidBody = this->RigidBody;
  o.splineSupport = static_cast<std::size_t>(this->SplineSupport);
  o.clusters = ParseClusters(this->Clusters);
  try
  {
    this->UpdateProgress(0.1);
    const imu::SignalTable out = imu::optical::fillGaps(in, o);
    this->UpdateProgress(0.9);
    vtkIMUTableConversion::ToVTK(out, output);
  }
  catch (const std::exception& e)
  {
    output->Initialize();
    vtkErrorMacro(<< e.what());
    return 0;
  }
  return 1;
}
