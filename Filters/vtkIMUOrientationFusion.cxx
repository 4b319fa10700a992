// SPDX-License-Identifier: BSD-3-Clause
#include "vtkIMUOrientationFusion.h"
#include "imu/base/LiveFields.h"

#include "vtkIMULiveWindow.h"
#include "vtkIMUSensorLoop.h"
#include "vtkIMUTableConversion.h"

#include "imu/fusion/Fusion.h"
#include "imu/fusion/FusionClassic.h"
#include "imu/fusion/FusionTrust.h"
#include "imu/fusion/FusionVQF.h"
#include "imu/fusion/MagnetometerCheck.h"
#include "imu/base/LiveWindow.h"
#include "imu/fusion/OrientationStream.h"
#include "imu/base/TimeSeries.h"

#include "vtkDataArray.h"
#include "vtkDataSetAttributes.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <thread>
#include <atomic>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkIMUOrientationFusion);

namespace
{
const char* MethodLabel(int m)
{
  switch (m)
  {
    case vtkIMUOrientationFusion::METHOD_DEFAULT:
      return "Default (most accurate for the input)";
    case vtkIMUOrientationFusion::METHOD_TRUST:
      return "Trust (Hahn & Marr 2017)";
    case vtkIMUOrientationFusion::METHOD_MADGWICK:
      return "Madgwick";
    case vtkIMUOrientationFusion::METHOD_MAHONY:
      return "Mahony";
    case vtkIMUOrientationFusion::METHOD_VQF:
      return "VQF";
    case vtkIMUOrientationFusion::METHOD_VQF_OFFLINE:
      return "VQF offline";
  }
  return "unknown";
}

/// The string value of a 1-value field-data string array (empty if absent).

/// Rows [from, from + n) of a 3-component column as row-major doubles: the
/// array's own memory when it is a vtkDoubleArray (no copy: the samples of a
/// one-hour session of 16 sensors at 148 Hz are 0.6 GB, and they were copied for
/// the magnetometer check and again for the fusion), else converted into `copy`.
/// nullptr for no rows, as the data() of an empty copy was.
const double* Rows3(vtkDataArray* a, std::size_t from, std::size_t n, std::vector<double>& copy)
{
  if (n == 0)
  {
    return nullptr;
  }
  if (auto* d = vtkDoubleArray::SafeDownCast(a))
  {
    return d->GetPointer(0) + 3 * from;
  }
  copy.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i)
  {
    a->GetTuple(static_cast<vtkIdType>(from + i), copy.data() + 3 * i);
  }
  return copy.data();
}

/// An output `<point>_ORNT` column: 4 components w, x, y, z, `rows` tuples.
vtkSmartPointer<vtkDoubleArray> NewOrientationArray(const std::string& name, vtkIdType rows)
{
  auto q = vtkSmartPointer<vtkDoubleArray>::New();
  q->SetName(name.c_str());
  q->SetNumberOfComponents(4);
  q->SetNumberOfTuples(rows);
  const char* comps[] = { "w", "x", "y", "z" };
  for (int c = 0; c < 4; ++c)
  {
    q->SetComponentName(c, comps[c]);
  }
  return q;
}

/// The whole 3-component column (its rows), as Rows3 above.
const double* Rows3(vtkDataArray* a, std::vector<double>& copy)
{
  return Rows3(a, 0, static_cast<std::size_t>(a->GetNumberOfTuples()), copy);
}

struct PointColumns
{
  vtkDataArray* acc = nullptr;
  vtkDataArray* gyr = nullptr;
  vtkDataArray* mag = nullptr;
};
} // namespace

struct vtkIMUOrientationFusion::vtkInternals
{
  vtkIMULiveWindow Live;
  /// One estimate per fused point of the session.
  std::map<std::string, std::unique_ptr<imu::fusion::OrientationStream>> Streams;
  /// The previous output's ORNT arrays: the cache of the rows fused before.
  std::map<std::string, vtkSmartPointer<vtkDoubleArray>> Previous;
  std::string WarnedSession; ///< session already warned that VQF offline is not live
  void Clear()
  {
    this->Live.Clear();
    this->Streams.clear();
    this->Previous.clear();
  }
};

vtkIMUOrientationFusion::vtkIMUOrientationFusion()
  : Internals(new vtkInternals)
{
}

vtkIMUOrientationFusion::~vtkIMUOrientationFusion()
{
  delete this->Internals;
}

void vtkIMUOrientationFusion::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Method: " << this->Method << " (" << MethodLabel(this->Method) << ")\n";
  os << indent << "UseMagnetometer: " << this->UseMagnetometer << "\n";
  os << indent << "MagnetometerUse: "
     << (this->MagnetometerUse == MAGNETOMETER_ALWAYS     ? "Always"
            : this->MagnetometerUse == MAGNETOMETER_NEVER ? "Never"
                                                          : "Automatic")
     << "\n";
  os << indent << "MagnetometerMaxNormSpread: " << this->MagnetometerMaxNormSpread << "\n";
  os << indent << "MagnetometerMaxDipSpread: " << this->MagnetometerMaxDipSpread << " deg\n";
  os << indent << "MagnetometerMaxDipDeviation: " << this->MagnetometerMaxDipDeviation << " deg\n";
  os << indent << "GyroFullScale: " << this->GyroFullScale << " deg/s\n";
  os << indent << "MadgwickBeta: " << this->MadgwickBeta << "\n";
  os << indent << "MahonyKp: " << this->MahonyKp << "\n";
  os << indent << "MahonyKi: " << this->MahonyKi << "\n";
  os << indent << "VQFTauAcc: " << this->VQFTauAcc << " s\n";
  os << indent << "VQFTauMag: " << this->VQFTauMag << " s\n";
  os << indent << "VQFRestBiasEstimation: " << this->VQFRestBiasEstimation << "\n";
  os << indent << "VQFMotionBiasEstimation: " << this->VQFMotionBiasEstimation << "\n";
  os << indent << "VQFMagDisturbanceRejection: " << this->VQFMagDisturbanceRejection << "\n";
}

int vtkIMUOrientationFusion::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkTable* input = vtkTable::GetData(inputVector[0], 0);
  vtkTable* output = vtkTable::GetData(outputVector, 0);
  if (!input || !output)
  {
    vtkErrorMacro("No input table.");
    return 0;
  }
  if (vtkIMUTableConversion::IsIdleLiveTable(input))
  {
    this->Internals->Clear();
    output->ShallowCopy(input); // a station without a session: nothing to fuse
    return 1;
  }
  vtkFieldData* inFd = input->GetFieldData();

  // The time column.
  vtkDataArray* timeArray = vtkDataArray::SafeDownCast(
    input->GetRowData()->GetAbstractArray(vtkIMUTableConversion::TimeColumnName()));
  if (!timeArray || timeArray->GetNumberOfComponents() != 1)
  {
    vtkErrorMacro("Input has no numeric 1-component '" << vtkIMUTableConversion::TimeColumnName()
                                                       << "' column (seconds).");
    return 0;
  }
  const vtkIdType rows = input->GetNumberOfRows();
  std::vector<double> time(static_cast<std::size_t>(rows));
  if (auto* td = vtkDoubleArray::SafeDownCast(timeArray))
  {
    std::copy(td->GetPointer(0), td->GetPointer(0) + rows, time.begin());
  }
  else
  {
    for (vtkIdType i = 0; i < rows; ++i)
    {
      time[i] = timeArray->GetComponent(i, 0);
    }
  }
  // The filters integrate over the time steps: a time that is not finite or
  // goes back would turn every orientation after it into NaN without a word.
  const std::string timeProblem = imu::checkTimeColumn(time);
  if (!timeProblem.empty())
  {
    vtkErrorMacro(<< "Input '" << vtkIMUTableConversion::TimeColumnName()
                  << "' column: " << timeProblem << ".");
    return 0;
  }

  // A live window (the live table contract) is fused incrementally.
  vtkInternals& live = *this->Internals;
  bool isLive = false;
  try
  {
    isLive = live.Live.Read(input) == vtkIMULiveWindow::Input::Live;
  }
  catch (const std::invalid_argument& e)
  {
    live.Clear();
    vtkErrorMacro(<< e.what());
    return 0;
  }
  const imu::stream::LiveWindow& window = live.Live.Window();
  if (!isLive)
  {
    live.Clear(); // a recorded table: no state kept
  }

  // Signals per tracked point, in column order.
  std::vector<std::string> order;
  std::map<std::string, PointColumns> points;
  std::map<std::string, bool> hadOrientation;
  for (vtkIdType c = 0; c < input->GetNumberOfColumns(); ++c)
  {
    vtkAbstractArray* col = input->GetColumn(c);
    const char* cname = col ? col->GetName() : nullptr;
    std::string point, type;
    if (!cname || !vtkIMUTableConversion::SplitName(cname, point, type))
    {
      continue;
    }
    if (type == "ORNT")
    {
      hadOrientation[point] = true;
      continue;
    }
    if (type != "ACCEL" && type != "GYRO" && type != "MAGN")
    {
      continue;
    }
    auto* a = vtkDataArray::SafeDownCast(col);
    if (!a || a->GetNumberOfComponents() != 3)
    {
      vtkErrorMacro("Column '" << cname << "' must be numeric with 3 components (x, y, z), it has "
                               << col->GetNumberOfComponents() << ".");
      return 0;
    }
    if (!points.count(point))
    {
      order.push_back(point);
    }
    PointColumns& pc = points[point];
    (type == "ACCEL" ? pc.acc : type == "GYRO" ? pc.gyr : pc.mag) = a;
  }

  // The method.
  imu::fusion::Method method = imu::fusion::Method::VQFOffline;
  switch (this->Method)
  {
    case METHOD_DEFAULT:
      method = vtkIMUTableConversion::FieldString(inFd, imu::livefield::Stream) == "1"
        ? imu::fusion::Method::VQF
        : imu::fusion::Method::VQFOffline;
      break;
    case METHOD_TRUST:
      method = imu::fusion::Method::Trust;
      break;
    case METHOD_MADGWICK:
      method = imu::fusion::Method::Madgwick;
      break;
    case METHOD_MAHONY:
      method = imu::fusion::Method::Mahony;
      break;
    case METHOD_VQF:
      method = imu::fusion::Method::VQF;
      break;
    default:
      method = imu::fusion::Method::VQFOffline;
      break;
  }
  if (isLive && method == imu::fusion::Method::VQFOffline)
  {
    if (live.WarnedSession != window.sessionId)
    {
      vtkWarningMacro("VQF offline needs the whole recording: on the live stream (session '"
        << window.sessionId << "') online VQF is used.");
      live.WarnedSession = window.sessionId;
    }
    method = imu::fusion::Method::VQF;
  }
  imu::fusion::TrustParams trust;
  trust.gyroFullScale = this->GyroFullScale * M_PI / 180.0;
  imu::fusion::MadgwickParams madgwick;
  madgwick.beta = this->MadgwickBeta;
  imu::fusion::MahonyParams mahony;
  mahony.kp = this->MahonyKp;
  mahony.ki = this->MahonyKi;
  imu::fusion::VQFParams vqf;
  vqf.tauAcc = this->VQFTauAcc;
  vqf.tauMag = this->VQFTauMag;
  vqf.restBiasEstEnabled = this->VQFRestBiasEstimation;
  vqf.motionBiasEstEnabled = this->VQFMotionBiasEstimation;
  vqf.magDistRejectionEnabled = this->VQFMagDisturbanceRejection;
  imu::fusion::MethodParams params;
  params.trust = &trust;
  params.madgwick = &madgwick;
  params.mahony = &mahony;
  params.vqf = &vqf;

  // Which points are fused.
  std::vector<std::string> fused;
  for (const auto& p : order)
  {
    const PointColumns& pc = points[p];
    if (!pc.acc && !pc.gyr)
    {
      continue; // magnetometer only: nothing to fuse
    }
    if (!pc.acc)
    {
      vtkErrorMacro("Tracked point '" << p << "' has " << p << "_GYRO but no " << p
                                      << "_ACCEL: its orientation cannot be estimated.");
      return 0;
    }
    if (!pc.gyr)
    {
      vtkWarningMacro(
        "Tracked point '" << p << "' has no " << p << "_GYRO: skipped (no " << p << "_ORNT).");
      continue;
    }
    fused.push_back(p);
  }

  // Which points use their magnetometer: every MAGN (Always, or Automatic on a
  // live stream, where the trial is not complete), none, or decided per sensor.
  std::map<std::string, bool> useMag;
  std::map<std::string, std::string> magNote;
  std::vector<std::string> withMag;
  for (const auto& p : fused)
  {
    const bool has = this->UseMagnetometer && this->MagnetometerUse != MAGNETOMETER_NEVER &&
      points[p].mag != nullptr;
    useMag[p] = has;
    if (has)
    {
      withMag.push_back(p);
    }
    else if (points[p].mag)
    {
      magNote[p] = this->UseMagnetometer ? "not used: MagnetometerUse is Never"
                                         : "not used: UseMagnetometer is off";
    }
  }
  std::string fellBack;
  if (!withMag.empty() && this->MagnetometerUse == MAGNETOMETER_AUTOMATIC && !isLive)
  {
    imu::fusion::MagnetometerCheckParams check;
    check.maxNormSpread = this->MagnetometerMaxNormSpread;
    check.maxDipSpread = this->MagnetometerMaxDipSpread;
    check.maxDipDeviation = this->MagnetometerMaxDipDeviation;
    std::vector<imu::fusion::MagnetometerCheck> checks(withMag.size());
    try
    {
      // The sensors side by side on every core (vtkIMUSensorLoop), each into its own entry.
      std::vector<std::string> failed(withMag.size());
      vtkIMUSensorLoop::For(0, static_cast<vtkIdType>(withMag.size()),
        [&](vtkIdType begin, vtkIdType end)
        {
          std::vector<double> gyrCopy, accCopy, magCopy; // only for columns that are not double
          for (vtkIdType k = begin; k < end; ++k)
          {
            const PointColumns& pc = points.at(withMag[static_cast<std::size_t>(k)]);
            try
            {
              imu::fusion::Samples s;
              s.n = time.size();
              s.time = time.data();
              s.gyr = Rows3(pc.gyr, gyrCopy);
              s.acc = Rows3(pc.acc, accCopy);
              s.mag = Rows3(pc.mag, magCopy);
              checks[static_cast<std::size_t>(k)] = imu::fusion::checkMagnetometer(s, check);
            }
            catch (const std::exception& e)
            {
              failed[static_cast<std::size_t>(k)] = e.what();
            }
          }
        });
      for (const auto& f : failed)
      {
        if (!f.empty())
        {
          throw std::runtime_error(f);
        }
      }
      imu::fusion::compareDips(checks, check);
    }
    catch (const std::exception& e)
    {
      vtkErrorMacro("Magnetometer check: " << e.what());
      return 0;
    }
    for (std::size_t i = 0; i < withMag.size(); ++i)
    {
      const std::string& p = withMag[i];
      const imu::fusion::MagnetometerCheck& c = checks[i];
      useMag[p] = c.usable;
      magNote[p] =
        c.usable ? "used: " + c.figures() : "not used: " + c.reason + " (" + c.figures() + ")";
      if (!c.usable)
      {
        fellBack += (fellBack.empty() ? "" : "; ") + p + " (" + c.reason + ")";
      }
    }
  }
  else
  {
    for (const auto& p : withMag)
    {
      magNote[p] = this->MagnetometerUse == MAGNETOMETER_ALWAYS
        ? "used: MagnetometerUse is Always (not checked)"
        : "used: live stream, not checked (the check needs the whole trial)";
    }
  }
  if (!fellBack.empty())
  {
    vtkWarningMacro("Magnetometer not used, fused 6D (z up, own heading), for the sensors whose "
                    "field is not the earth's over the trial (MagnetometerUse Automatic): "
      << fellBack << ".");
  }

  // Output: the input with the ORNT columns added or replaced; own field data.
  output->ShallowCopy(input);
  vtkNew<vtkFieldData> fd;
  fd->ShallowCopy(inFd);
  output->SetFieldData(fd);
  vtkNew<vtkStringArray> replaced;
  replaced->SetName("OrientationReplaced");
  std::vector<std::string> outNames;

  // Live: what the state depends on, and what this update has to do.
  imu::stream::UpdatePlan plan;
  std::string key;
  if (isLive)
  {
    std::ostringstream k;
    k.precision(17);
    k << imu::fusion::methodName(method) << "/" << this->UseMagnetometer << "/"
      << this->GyroFullScale << "/" << this->MadgwickBeta << "/" << this->MahonyKp << "/"
      << this->MahonyKi << "/" << this->VQFTauAcc << "/" << this->VQFTauMag << "/"
      << this->VQFRestBiasEstimation << this->VQFMotionBiasEstimation
      << this->VQFMagDisturbanceRejection;
    for (const auto& p : fused)
    {
      k << "/" << p << (useMag[p] ? ":9D" : ":6D");
    }
    key = k.str();
    plan = live.Live.Plan(key, time.data());
    if (plan.reset)
    {
      live.Streams.clear();
      live.Previous.clear();
      try
      {
        for (const auto& p : fused)
        {
          live.Streams[p] = imu::fusion::makeOrientationStream(method, params);
        }
      }
      catch (const std::exception& e)
      {
        live.Clear();
        output->Initialize();
        vtkErrorMacro("Live orientation fusion: " << e.what());
        return 0;
      }
    }
  }
  std::map<std::string, vtkSmartPointer<vtkDoubleArray>> current;
  std::size_t liveFinal = plan.cachedRows + plan.newRows; // rows with their final ORNT
  std::vector<std::size_t> offline; // indices into `fused` fused below, after the live loop

  for (std::size_t i = 0; i < fused.size(); ++i)
  {
    const std::string& p = fused[i];
    const PointColumns& pc = points[p];
    const bool pointUsesMag = useMag[p];
    if (isLive)
    {
      // Cached rows from the previous output, new rows from the carried state.
      const std::string name = p + "_ORNT";
      auto q = NewOrientationArray(name, rows);
      double* dst = q->GetPointer(0);
      if (plan.cachedRows > 0)
      {
        vtkIMULiveWindow::CopyCachedRows(plan, live.Previous.at(name), q);
      }
      std::vector<double> gyrCopy, accCopy, magCopy;
      imu::fusion::Samples s;
      s.n = plan.newRows;
      s.time = time.data() + plan.cachedRows;
      s.gyr = Rows3(pc.gyr, plan.cachedRows, plan.newRows, gyrCopy);
      s.acc = Rows3(pc.acc, plan.cachedRows, plan.newRows, accCopy);
      s.mag = pointUsesMag ? Rows3(pc.mag, plan.cachedRows, plan.newRows, magCopy) : nullptr;
      std::size_t used = 0;
      try
      {
        used = live.Streams.at(p)->process(s, dst + 4 * plan.cachedRows);
      }
      catch (const std::exception& e)
      {
        live.Clear();
        output->Initialize();
        vtkErrorMacro("Tracked point '"
          << p << "': " << e.what() << " (live window from session sample " << window.firstSample
          << ")");
        return 0;
      }
      if (i > 0 && plan.cachedRows + used != liveFinal)
      {
        live.Clear();
        output->Initialize();
        vtkErrorMacro("Live orientation fusion: the points consumed different numbers of samples");
        return 0;
      }
      liveFinal = plan.cachedRows + used;
      // Rows the stream holds back (VQF before its first step) are NaN for now.
      std::fill(dst + 4 * liveFinal, dst + 4 * static_cast<std::size_t>(rows),
        std::numeric_limits<double>::quiet_NaN());
      output->GetRowData()->AddArray(q); // replaces a column of the same name
      current[name] = q;
      if (hadOrientation.count(p))
      {
        replaced->InsertNextValue(name);
      }
      outNames.push_back(name);
      vtkIMUTableConversion::SetFieldString(fd, name + "_MODE", pointUsesMag ? "9D" : "6D");
      this->UpdateProgress(static_cast<double>(i + 1) / fused.size());
      continue;
    }
    offline.push_back(i);
  }

  // Offline: the sensors are independent, so they are fused side by side on every core
  // (vtkIMUSensorLoop; one after another with a user's Sequential backend, the same numbers).
  // Each point's output array is made first; the work writes only into its own array.
  if (!isLive && !offline.empty())
  {
    std::vector<vtkSmartPointer<vtkDoubleArray>> arrays(offline.size());
    for (std::size_t k = 0; k < offline.size(); ++k)
    {
      arrays[k] = NewOrientationArray(fused[offline[k]] + "_ORNT", rows);
    }
    std::vector<std::string> errors(offline.size());
    std::atomic<std::size_t> done{ 0 };
    const std::thread::id caller = std::this_thread::get_id();
    vtkIMUSensorLoop::For(0, static_cast<vtkIdType>(offline.size()),
      [&](vtkIdType begin, vtkIdType end)
      {
        for (vtkIdType k = begin; k < end; ++k)
        {
          const std::string& p = fused[offline[static_cast<std::size_t>(k)]];
          const PointColumns& pc = points.at(p);
          const bool pointUsesMag = useMag.at(p);
          try
          {
            std::vector<double> gyrCopy, accCopy, magCopy;
            imu::fusion::Samples s;
            s.n = time.size();
            s.time = time.data();
            s.gyr = Rows3(pc.gyr, gyrCopy);
            s.acc = Rows3(pc.acc, accCopy);
            s.mag = pointUsesMag ? Rows3(pc.mag, magCopy) : nullptr;
            imu::fusion::run(method, s, params, arrays[static_cast<std::size_t>(k)]->GetPointer(0));
          }
          catch (const std::exception& e)
          {
            errors[static_cast<std::size_t>(k)] = e.what();
          }
          const std::size_t n = ++done;
          if (std::this_thread::get_id() ==
            caller) // progress events only from the pipeline's thread
          {
            this->UpdateProgress(static_cast<double>(n) / static_cast<double>(offline.size()));
          }
        }
      });
    for (std::size_t k = 0; k < offline.size(); ++k)
    {
      const std::string& p = fused[offline[k]];
      if (!errors[k].empty())
      {
        output->Initialize();
        vtkErrorMacro("Tracked point '" << p << "': " << errors[k]);
        return 0;
      }
      const std::string name = p + "_ORNT";
      output->GetRowData()->AddArray(arrays[k]); // replaces a column of the same name
      if (hadOrientation.count(p))
      {
        replaced->InsertNextValue(name);
      }
      outNames.push_back(name);
      vtkIMUTableConversion::SetFieldString(fd, name + "_MODE", useMag[p] ? "9D" : "6D");
    }
    this->UpdateProgress(1.0);
  }

  if (isLive)
  {
    live.Previous.swap(current);
    live.Live.Commit(key, liveFinal, time.data());
    live.Live.WriteProgress(fd, liveFinal - plan.cachedRows, liveFinal);
    vtkIMUTableConversion::SetFieldString(fd, "OrientationLiveUpdate",
      plan.reset ? "state reset: " + plan.reason : std::string("continued"));
  }
  vtkIMUTableConversion::SetFieldString(fd, "OrientationMethod", imu::fusion::methodName(method));
  if (!magNote.empty())
  {
    vtkNew<vtkStringArray> magUse;
    magUse->SetName("MagnetometerUse");
    magUse->SetNumberOfComponents(2);
    magUse->SetComponentName(0, "point");
    magUse->SetComponentName(1, "decision");
    for (const auto& p : fused)
    {
      if (magNote.count(p))
      {
        magUse->InsertNextValue(p);
        magUse->InsertNextValue(magNote[p]);
      }
    }
    fd->AddArray(magUse);
  }
  if (replaced->GetNumberOfValues() > 0)
  {
    fd->AddArray(replaced);
  }
  // Units: a new copy with the ORNT entries added (or their unit set).
  vtkNew<vtkStringArray> units;
  units->SetName("Units");
  units->SetNumberOfComponents(2);
  auto* inUnits = vtkStringArray::SafeDownCast(inFd ? inFd->GetAbstractArray("Units") : nullptr);
  if (inUnits && inUnits->GetNumberOfComponents() == 2)
  {
    for (vtkIdType t = 0; t < inUnits->GetNumberOfTuples(); ++t)
    {
      const std::string n = inUnits->GetValue(2 * t);
      bool isOut = false;
      for (const auto& o : outNames)
      {
        isOut = isOut || o == n;
      }
      if (!isOut)
      {
        units->InsertNextValue(n);
        units->InsertNextValue(inUnits->GetValue(2 * t + 1));
      }
    }
  }
  for (const auto& o : outNames)
  {
    units->InsertNextValue(o);
    units->InsertNextValue(vtkIMUTableConversion::ContractUnit("ORNT"));
  }
  fd->AddArray(units);
  this->UpdateProgress(1.0);
  return 1;
}
