// SPDX-License-Identifier: BSD-3-Clause
#include "vtkIMUButterworthFilter.h"
#include "imu/base/LiveFields.h"

#include "vtkIMULiveWindow.h"
#include "vtkIMUSensorLoop.h"
#include "vtkIMUTableConversion.h"

#include "imu/conditioning/Butterworth.h"
#include "imu/base/LiveWindow.h"

#include "vtkDataArray.h"
#include "vtkDataSetAttributes.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

vtkStandardNewMacro(vtkIMUButterworthFilter);

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace
{
/// Gives `array` room for `tuples` tuples. Large outputs (an hour of 16 sensors is
/// hundreds of MB) get memory aligned to 2 MiB and marked for transparent huge
/// pages where the kernel offers them (Linux madvise mode), so that writing the
/// output costs hundreds of page faults instead of hundreds of thousands — on a
/// VM that first touch costs more than the filtering itself. Elsewhere, or when
/// that fails, the ordinary allocation.
void AllocateOutput(vtkDoubleArray* array, vtkIdType tuples)
{
  const std::size_t values =
    static_cast<std::size_t>(tuples) * static_cast<std::size_t>(array->GetNumberOfComponents());
  const std::size_t bytes = values * sizeof(double);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::size_t huge = std::size_t(2) << 20;
  if (bytes >= 4 * huge)
  {
    void* memory = nullptr;
    const std::size_t rounded = (bytes + huge - 1) / huge * huge;
    if (posix_memalign(&memory, huge, rounded) == 0)
    {
      madvise(memory, rounded, MADV_HUGEPAGE); // a hint: failure just means small pages
      array->SetArray(static_cast<double*>(memory), static_cast<vtkIdType>(values), 0,
        vtkAbstractArray::VTK_DATA_ARRAY_FREE);
      return;
    }
  }
#endif
  (void)bytes;
  array->SetNumberOfTuples(tuples);
}

std::set<std::string> SplitWords(const std::string& text)
{
  std::set<std::string> words;
  std::string word;
  for (const char c : text + " ")
  {
    if (c == ' ' || c == ',' || c == ';' || c == '\t' || c == '\n')
    {
      if (!word.empty())
      {
        words.insert(word);
      }
      word.clear();
    }
    else
    {
      word += c;
    }
  }
  return words;
}

/// The value of a 1-value field-data string array (empty if absent).

/// The ButterworthSOS field array: one tuple b0 b1 b2 a0 a1 a2 per section.
void AddSosArray(vtkFieldData* fd, const imu::SosMatrix& sos)
{
  vtkNew<vtkDoubleArray> sosArray;
  sosArray->SetName("ButterworthSOS");
  sosArray->SetNumberOfComponents(6);
  const char* coefficientNames[6] = { "b0", "b1", "b2", "a0", "a1", "a2" };
  for (int k = 0; k < 6; ++k)
  {
    sosArray->SetComponentName(k, coefficientNames[k]);
  }
  for (const auto& s : sos)
  {
    sosArray->InsertNextTuple(s.data());
  }
  fd->AddArray(sosArray);
}

const char* ModeName(int mode)
{
  return mode == vtkIMUButterworthFilter::ZERO_PHASE ? "ZeroPhase" : "Causal";
}

imu::FilterBand Band(int type)
{
  switch (type)
  {
    case vtkIMUButterworthFilter::HIGH_PASS:
      return imu::FilterBand::HighPass;
    case vtkIMUButterworthFilter::BAND_PASS:
      return imu::FilterBand::BandPass;
    case vtkIMUButterworthFilter::BAND_STOP:
      return imu::FilterBand::BandStop;
    default:
      return imu::FilterBand::LowPass;
  }
}

/// Sampling rate from a uniform time column; an error message when it is not.
double RateFromTime(vtkTable* table, std::string& error)
{
  auto* time =
    vtkDataArray::SafeDownCast(table->GetColumnByName(vtkIMUTableConversion::TimeColumnName()));
  if (!time || time->GetNumberOfComponents() != 1 || time->GetNumberOfTuples() < 2)
  {
    error = "no sampling rate: set SamplingFrequency, or give the table a 'SamplingFrequency' "
            "field or a 'time' column of at least 2 samples";
    return 0.0;
  }
  const vtkIdType n = time->GetNumberOfTuples();
  const double t0 = time->GetComponent(0, 0);
  const double t1 = time->GetComponent(n - 1, 0);
  const double mean = (t1 - t0) / static_cast<double>(n - 1);
  if (!std::isfinite(mean) || !(mean > 0.0))
  {
    error = "column 'time' does not increase: cannot derive the sampling rate (set "
            "SamplingFrequency)";
    return 0.0;
  }
  for (vtkIdType i = 1; i < n; ++i)
  {
    const double dt = time->GetComponent(i, 0) - time->GetComponent(i - 1, 0);
    if (!(std::abs(dt - mean) <= 0.01 * mean))
    {
      std::ostringstream s;
      s << "column 'time' is not uniformly sampled (row " << i << ": step " << dt
        << " s, mean step " << mean << " s): set SamplingFrequency";
      error = s.str();
      return 0.0;
    }
  }
  return 1.0 / mean;
}
}

/// The state of the live path (see the class documentation).
struct vtkIMUButterworthFilter::vtkInternals
{
  vtkIMULiveWindow Live;
  imu::SosMatrix Sos;
  /// One causal filter per component of every filtered array of the session.
  std::map<std::string, std::vector<imu::CausalSosFilter>> Filters;
  /// The previous output's filtered arrays: the cache of the rows processed before.
  std::map<std::string, vtkSmartPointer<vtkDoubleArray>> Previous;
  std::string WarnedSession; ///< session already warned that zero-phase is not live
  void Clear()
  {
    this->Live.Clear();
    this->Filters.clear();
    this->Previous.clear();
  }
};

vtkIMUButterworthFilter::vtkIMUButterworthFilter()
  : Internals(new vtkInternals)
{
}

vtkIMUButterworthFilter::~vtkIMUButterworthFilter()
{
  delete this->Internals;
}

void vtkIMUButterworthFilter::AddSelectedArray(const char* name)
{
  if (name && *name)
  {
    this->SelectedArrays.emplace_back(name);
    this->Modified();
  }
}

void vtkIMUButterworthFilter::ClearSelectedArrays()
{
  if (!this->SelectedArrays.empty())
  {
    this->SelectedArrays.clear();
    this->Modified();
  }
}

const char* vtkIMUButterworthFilter::GetSelectedArray(int i) const
{
  return i >= 0 && i < static_cast<int>(this->SelectedArrays.size())
    ? this->SelectedArrays[static_cast<std::size_t>(i)].c_str()
    : nullptr;
}

vtkIMUButterworthFilter::Design vtkIMUButterworthFilter::ActiveDesign() const
{
  Design design{ this->FilterType, this->Order, this->CutoffFrequency, this->CutoffFrequency2,
    this->Mode, this->Types, this->SelectedArrays };
  if (this->Preset == PRESET_THESIS)
  {
    const imu::PrefilterSettings thesis = imu::thesisPrefilter();
    design.FilterType = LOW_PASS; // thesis.band
    design.Order = thesis.order;
    design.CutoffFrequency = thesis.cutoffHz;
    design.CutoffFrequency2 = thesis.cutoff2Hz;
    design.Mode = thesis.mode == imu::FilterMode::ZeroPhase ? ZERO_PHASE : CAUSAL;
    design.Types.clear();
    for (const auto& type : thesis.types)
    {
      design.Types += (design.Types.empty() ? "" : " ") + type;
    }
    design.SelectedArrays.clear();
  }
  return design;
}

void vtkIMUButterworthFilter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Preset: "
     << (this->Preset == PRESET_THESIS ? "Thesis (5 Hz on ACCEL, GYRO, MAGN)" : "Default") << "\n";
  os << indent << "FilterType: " << imu::filterBandName(Band(this->FilterType)) << "\n";
  os << indent << "Order: " << this->Order << "\n";
  os << indent << "CutoffFrequency: " << this->CutoffFrequency << " Hz\n";
  os << indent << "CutoffFrequency2: " << this->CutoffFrequency2 << " Hz\n";
  os << indent << "Mode: " << ModeName(this->Mode) << "\n";
  os << indent << "InitialState: " << (this->InitialState == STEADY_STATE ? "SteadyState" : "Zero")
     << "\n";
  os << indent << "Types: \"" << this->Types << "\"\n";
  os << indent << "SelectedArrays:";
  for (const auto& a : this->SelectedArrays)
  {
    os << " " << a;
  }
  os << "\n";
  os << indent << "SamplingFrequency: " << this->SamplingFrequency << "\n";
}

int vtkIMUButterworthFilter::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkTable* input = vtkTable::GetData(inputVector[0]->GetInformationObject(0));
  vtkTable* output = vtkTable::GetData(outputVector->GetInformationObject(0));
  if (!input || !output)
  {
    vtkErrorMacro(<< "missing input or output table");
    return 0;
  }
  output->ShallowCopy(input);
  vtkNew<vtkFieldData> fieldData;
  if (input->GetFieldData())
  {
    fieldData->ShallowCopy(input->GetFieldData());
  }
  output->SetFieldData(fieldData);
  // A live window (the live table contract) is filtered incrementally.
  bool live = false;
  try
  {
    const vtkIMULiveWindow::Input kind = this->Internals->Live.Read(input);
    if (kind == vtkIMULiveWindow::Input::Idle)
    {
      this->Internals->Clear();
      return 1; // a station without a session: nothing to filter, passed on as it is
    }
    live = kind == vtkIMULiveWindow::Input::Live;
  }
  catch (const std::invalid_argument& e)
  {
    output->Initialize();
    this->Internals->Clear();
    vtkErrorMacro(<< e.what());
    return 0;
  }
  if (!live)
  {
    this->Internals->Clear(); // a recorded table: no state kept
  }

  // The sampling rate: property, field data, or a uniform time column.
  double fs = this->SamplingFrequency;
  std::string rateSource = "property SamplingFrequency";
  if (!(fs > 0.0))
  {
    fs = vtkIMUTableConversion::GetSamplingFrequency(input->GetFieldData());
    rateSource = "field data SamplingFrequency";
  }
  if (!std::isfinite(fs) || !(fs > 0.0))
  {
    std::string error;
    fs = RateFromTime(input, error);
    rateSource = "time column";
    if (!error.empty())
    {
      vtkErrorMacro(<< error);
      return 0;
    }
  }

  const Design design = this->ActiveDesign();
  imu::SosMatrix sos;
  try
  {
    sos = imu::butterworthSos(
      design.Order, Band(design.FilterType), design.CutoffFrequency, design.CutoffFrequency2, fs);
  }
  catch (const std::invalid_argument& e)
  {
    vtkErrorMacro(<< e.what() << " (sampling rate from the " << rateSource << ")");
    return 0;
  }

  // Which arrays.
  const std::set<std::string> types = SplitWords(design.Types);
  std::vector<std::string> names;
  vtkIdType columns = input->GetNumberOfColumns();
  for (vtkIdType c = 0; c < columns; ++c)
  {
    const char* cname = input->GetColumnName(c);
    const std::string name = cname ? cname : "";
    if (name.empty() || name == vtkIMUTableConversion::TimeColumnName())
    {
      continue;
    }
    bool wanted = false;
    if (!design.SelectedArrays.empty())
    {
      wanted = std::find(design.SelectedArrays.begin(), design.SelectedArrays.end(), name) !=
        design.SelectedArrays.end();
    }
    else
    {
      std::string point, type;
      wanted = vtkIMUTableConversion::SplitName(name, point, type) && types.count(type) > 0;
    }
    if (!wanted)
    {
      continue;
    }
    if (!vtkDataArray::SafeDownCast(input->GetColumn(c)))
    {
      vtkWarningMacro(<< "array '" << name << "' is not numeric and is not filtered");
      continue;
    }
    names.push_back(name);
  }
  for (const auto& wantedName : design.SelectedArrays)
  {
    if (std::find(names.begin(), names.end(), wantedName) == names.end() &&
      wantedName != vtkIMUTableConversion::TimeColumnName() &&
      !input->GetColumnByName(wantedName.c_str()))
    {
      vtkWarningMacro(<< "selected array '" << wantedName << "' is not in the input table");
    }
  }

  std::size_t channels = 0;
  for (const auto& name : names)
  {
    channels += static_cast<std::size_t>(
      vtkDataArray::SafeDownCast(input->GetColumnByName(name.c_str()))->GetNumberOfComponents());
  }

  const imu::FilterMode mode =
    design.Mode == ZERO_PHASE ? imu::FilterMode::ZeroPhase : imu::FilterMode::Causal;
  const imu::InitialState initial =
    this->InitialState == STEADY_STATE ? imu::InitialState::SteadyState : imu::InitialState::Zero;
  const std::size_t padding = imu::sosfiltfiltDefaultPadding(sos);
  // The rate in use (SamplingFrequency 0 takes it from the table), shown beside the property.
  vtkIMUTableConversion::AddFieldDoubles(fieldData, "SamplingFrequencyUsed", &fs, 1);
  if (live)
  {
    this->Internals->Sos = sos;
    return this->RequestLive(input, output, fieldData, fs, rateSource, names, design);
  }

  // Offline: the arrays are independent, so they are filtered side by side on every core
  // (vtkIMUSensorLoop; each array's arithmetic is the same whichever thread does it, so
  // the output is the same to the bit). VTK objects are made and added
  // on this thread only; the workers see raw pointers.
  struct Job
  {
    vtkSmartPointer<vtkDoubleArray> out;
    vtkSmartPointer<vtkDoubleArray> in; ///< the input as doubles (the input itself, or a copy)
    std::size_t comps = 0, rows = 0;
    std::vector<imu::GapSummary> summaries;
  };
  std::vector<Job> jobs;
  for (const auto& name : names)
  {
    auto* in = vtkDataArray::SafeDownCast(input->GetColumnByName(name.c_str()));
    Job job;
    job.comps = static_cast<std::size_t>(in->GetNumberOfComponents());
    job.rows = static_cast<std::size_t>(in->GetNumberOfTuples());
    job.in = vtkDoubleArray::SafeDownCast(in);
    if (!job.in)
    {
      job.in = vtkSmartPointer<vtkDoubleArray>::New(); // another numeric type: as doubles
      job.in->DeepCopy(in);
    }
    job.out = vtkSmartPointer<vtkDoubleArray>::New();
    job.out->SetName(name.c_str());
    job.out->SetNumberOfComponents(static_cast<int>(job.comps));
    for (int k = 0; k < static_cast<int>(job.comps); ++k)
    {
      if (in->GetComponentName(k))
      {
        job.out->SetComponentName(k, in->GetComponentName(k));
      }
    }
    AllocateOutput(job.out, static_cast<vtkIdType>(job.rows));
    job.summaries.resize(job.comps);
    jobs.push_back(std::move(job));
  }
  auto filterJob = [&](Job& job)
  {
    const std::size_t n = job.rows, nc = job.comps;
    const double* raw = job.in->GetPointer(0);
    double* dst = job.out->GetPointer(0);
    if (mode == imu::FilterMode::ZeroPhase && n > padding &&
      std::all_of(raw, raw + n * nc, [](double v) { return std::isfinite(v); }))
    {
      // The common case (no gaps): the components straight from the interleaved input
      // to the interleaved output, in lockstep.
      std::vector<const double*> src;
      std::vector<double*> dstc;
      for (std::size_t k = 0; k < nc; ++k)
      {
        src.push_back(raw + k);
        dstc.push_back(dst + k);
      }
      imu::sosfiltfiltChannels(sos, src.data(), dstc.data(), nc, n, nc, nc);
      for (auto& summary : job.summaries)
      {
        summary = imu::GapSummary();
        summary.runs = 1;
      }
      return;
    }
    // Gaps (or causal, or short): each component de-interleaved, filtered run by run.
    std::vector<double> channel(n);
    for (std::size_t k = 0; k < nc; ++k)
    {
      for (std::size_t i = 0; i < n; ++i)
      {
        channel[i] = raw[i * nc + k];
      }
      job.summaries[k] = imu::filterWithGaps(sos, mode, initial, channel.data(), channel.data(), n);
      for (std::size_t i = 0; i < n; ++i)
      {
        dst[i * nc + k] = channel[i];
      }
    }
  };
  // In batches of a few arrays per thread, so that the progress bar moves (UpdateProgress
  // is called on this thread only, between batches).
  const std::size_t batch = std::max<std::size_t>(
    1, 2 * static_cast<std::size_t>(vtkSMPTools::GetEstimatedNumberOfThreads()));
  std::size_t done = 0;
  for (std::size_t first = 0; first < jobs.size() && !this->GetAbortExecute(); first += batch)
  {
    const std::size_t last = std::min(jobs.size(), first + batch);
    vtkIMUSensorLoop::For(static_cast<vtkIdType>(first), static_cast<vtkIdType>(last),
      [&](vtkIdType b, vtkIdType e)
      {
        for (vtkIdType j = b; j < e; ++j)
        {
          filterJob(jobs[static_cast<std::size_t>(j)]);
        }
      });
    for (std::size_t j = first; j < last; ++j)
    {
      done += jobs[j].comps;
    }
    this->UpdateProgress(
      static_cast<double>(done) / static_cast<double>(std::max<std::size_t>(channels, 1)));
  }
  if (this->GetAbortExecute())
  {
    jobs.clear(); // an aborted run passes the input on unfiltered
  }
  std::size_t totalGaps = 0, totalShort = 0;
  for (std::size_t j = 0; j < jobs.size(); ++j)
  {
    const Job& job = jobs[j];
    vtkNew<vtkIdTypeArray> gaps;
    gaps->SetName(("FilterGaps_" + names[j]).c_str());
    gaps->SetNumberOfComponents(3);
    gaps->SetComponentName(0, "runs");
    gaps->SetComponentName(1, "gap_samples");
    gaps->SetComponentName(2, "short_runs");
    gaps->SetNumberOfTuples(static_cast<vtkIdType>(job.comps));
    for (std::size_t k = 0; k < job.comps; ++k)
    {
      const imu::GapSummary& summary = job.summaries[k];
      const vtkIdType tuple[3] = { static_cast<vtkIdType>(summary.runs),
        static_cast<vtkIdType>(summary.gapSamples), static_cast<vtkIdType>(summary.shortRuns) };
      gaps->SetTypedTuple(static_cast<vtkIdType>(k), tuple);
      totalGaps += summary.gapSamples;
      totalShort += summary.shortRuns;
    }
    output->GetRowData()->AddArray(job.out); // same name: replaces the column in place
    fieldData->AddArray(gaps);
  }

  std::ostringstream what;
  what.precision(10);
  what << this->DesignText(design);
  what << ", sampling rate " << fs << " Hz (" << rateSource << "), " << sos.size()
       << " second-order sections; ";
  if (mode == imu::FilterMode::ZeroPhase)
  {
    what << "zero-phase forward-backward (scipy sosfiltfilt, odd padding of " << padding
         << " samples; effective order " << 2 * design.Order << ", -6 dB at the cutoff)";
  }
  else
  {
    what << "causal one pass (scipy sosfilt, "
         << (initial == imu::InitialState::SteadyState ? "steady-state start" : "zero start")
         << ")";
  }
  what << "; arrays:";
  for (const auto& name : names)
  {
    what << " " << name;
  }
  what << "; each run of finite samples filtered separately, " << totalGaps
       << " non-finite samples kept";
  if (mode == imu::FilterMode::ZeroPhase)
  {
    what << ", " << totalShort
         << " runs shorter than the padding filtered with padlen = run length - 1";
  }
  vtkNew<vtkStringArray> description;
  description->SetName("ButterworthFilter");
  description->InsertNextValue(what.str());
  fieldData->AddArray(description);

  AddSosArray(fieldData, sos);
  return 1;
}

std::string vtkIMUButterworthFilter::DesignText(const Design& design) const
{
  std::ostringstream what;
  what.precision(10);
  if (this->Preset == PRESET_THESIS)
  {
    what << "preset Thesis (the thesis's incoming-data filter): ";
  }
  what << imu::filterBandName(Band(design.FilterType)) << " Butterworth, order " << design.Order;
  if (design.FilterType == BAND_PASS || design.FilterType == BAND_STOP)
  {
    what << ", band " << design.CutoffFrequency << " - " << design.CutoffFrequency2 << " Hz";
  }
  else
  {
    what << ", cutoff " << design.CutoffFrequency << " Hz";
  }
  return what.str();
}

int vtkIMUButterworthFilter::RequestLive(vtkTable* input, vtkTable* output, vtkFieldData* fieldData,
  double fs, const std::string& rateSource, const std::vector<std::string>& names,
  const Design& design)
{
  vtkInternals& in = *this->Internals;
  const imu::stream::LiveWindow& window = in.Live.Window();
  if (design.Mode == ZERO_PHASE && in.WarnedSession != window.sessionId)
  {
    vtkWarningMacro(<< "Mode ZeroPhase needs the whole recording: on the live stream (session '"
                    << window.sessionId << "') the causal filter is used");
    in.WarnedSession = window.sessionId;
  }
  const imu::InitialState initial =
    this->InitialState == STEADY_STATE ? imu::InitialState::SteadyState : imu::InitialState::Zero;

  // What the state depends on: the design, the start rule and the channels.
  // The rate is compared to 12 digits so that a rate derived from the time
  // column of each window does not reset the state for a last-digit change.
  std::ostringstream key;
  key.precision(12);
  key << design.FilterType << "/" << design.Order << "/" << design.CutoffFrequency << "/"
      << design.CutoffFrequency2 << "/" << this->InitialState << "/" << fs;
  for (const auto& name : names)
  {
    key
      << "/" << name << ":"
      << vtkDataArray::SafeDownCast(input->GetColumnByName(name.c_str()))->GetNumberOfComponents();
  }
  const std::size_t rows = window.rows;
  std::vector<double> time;
  if (auto* t =
        vtkDataArray::SafeDownCast(input->GetColumnByName(vtkIMUTableConversion::TimeColumnName())))
  {
    time.resize(rows);
    for (std::size_t i = 0; i < rows; ++i)
    {
      time[i] = t->GetComponent(static_cast<vtkIdType>(i), 0);
    }
  }
  const double* timePtr = time.empty() ? nullptr : time.data();
  const imu::stream::UpdatePlan plan = in.Live.Plan(key.str(), timePtr);
  if (plan.reset)
  {
    in.Filters.clear();
    in.Previous.clear();
    for (const auto& name : names)
    {
      const int comps =
        vtkDataArray::SafeDownCast(input->GetColumnByName(name.c_str()))->GetNumberOfComponents();
      in.Filters[name].assign(
        static_cast<std::size_t>(comps), imu::CausalSosFilter(in.Sos, initial));
    }
  }

  std::map<std::string, vtkSmartPointer<vtkDoubleArray>> current;
  std::size_t done = 0;
  std::vector<double> buffer;
  for (const auto& name : names)
  {
    auto* src = vtkDataArray::SafeDownCast(input->GetColumnByName(name.c_str()));
    const int comps = src->GetNumberOfComponents();
    const std::size_t nc = static_cast<std::size_t>(comps);
    auto out = vtkSmartPointer<vtkDoubleArray>::New();
    out->SetName(name.c_str());
    out->SetNumberOfComponents(comps);
    for (int k = 0; k < comps; ++k)
    {
      if (src->GetComponentName(k))
      {
        out->SetComponentName(k, src->GetComponentName(k));
      }
    }
    out->SetNumberOfTuples(static_cast<vtkIdType>(rows));
    double* dst = out->GetPointer(0);
    // Rows processed before: from the previous output.
    if (plan.cachedRows > 0)
    {
      vtkIMULiveWindow::CopyCachedRows(plan, in.Previous.at(name), out);
    }
    // New rows: the filters continue.
    buffer.resize(plan.newRows * nc);
    auto* doubles = vtkDoubleArray::SafeDownCast(src);
    for (std::size_t i = 0; i < plan.newRows; ++i)
    {
      for (int k = 0; k < comps; ++k)
      {
        buffer[i * nc + static_cast<std::size_t>(k)] = doubles
          ? doubles->GetPointer(0)[(plan.cachedRows + i) * nc + static_cast<std::size_t>(k)]
          : src->GetComponent(static_cast<vtkIdType>(plan.cachedRows + i), k);
      }
    }
    // Rows whose input is not final yet: NaN now, filtered with a later update.
    std::fill(dst + (plan.cachedRows + plan.newRows) * nc, dst + rows * nc,
      std::numeric_limits<double>::quiet_NaN());
    std::vector<imu::CausalSosFilter>& filters = in.Filters.at(name);
    vtkNew<vtkIdTypeArray> gaps;
    gaps->SetName(("FilterGaps_" + name).c_str());
    gaps->SetNumberOfComponents(3);
    gaps->SetComponentName(0, "runs");
    gaps->SetComponentName(1, "gap_samples");
    gaps->SetComponentName(2, "short_runs");
    gaps->SetNumberOfTuples(comps);
    for (int k = 0; k < comps; ++k)
    {
      imu::CausalSosFilter& f = filters[static_cast<std::size_t>(k)];
      f.process(buffer.data() + k, dst + plan.cachedRows * nc + static_cast<std::size_t>(k),
        plan.newRows, nc, nc);
      const vtkIdType tuple[3] = { static_cast<vtkIdType>(f.runs()),
        static_cast<vtkIdType>(f.gapSamples()), 0 };
      gaps->SetTypedTuple(k, tuple);
    }
    output->GetRowData()->AddArray(out); // same name: replaces the column in place
    fieldData->AddArray(gaps);
    current[name] = out;
    ++done;
    this->UpdateProgress(static_cast<double>(done) / static_cast<double>(names.size()));
  }
  in.Previous.swap(current);
  const std::size_t finalRows = plan.cachedRows + plan.newRows;
  in.Live.Commit(key.str(), finalRows, timePtr);

  std::ostringstream what;
  what.precision(10);
  what << this->DesignText(design);
  what << ", sampling rate " << fs << " Hz (" << rateSource << "), " << in.Sos.size()
       << " second-order sections; live stream (session '" << window.sessionId
       << "'): causal one pass (scipy sosfilt, "
       << (initial == imu::InitialState::SteadyState ? "steady-state start" : "zero start")
       << "), state carried between updates; " << plan.newRows << " new rows filtered, "
       << plan.cachedRows << " from the previous update";
  if (plan.reset)
  {
    what << "; state reset: " << plan.reason;
  }
  if (design.Mode == ZERO_PHASE)
  {
    what << "; ZeroPhase requested, causal used (live stream)";
  }
  what << "; arrays:";
  for (const auto& name : names)
  {
    what << " " << name;
  }
  vtkIMUTableConversion::SetFieldString(fieldData, "ButterworthFilter", what.str());
  AddSosArray(fieldData, in.Sos);
  in.Live.WriteProgress(fieldData, plan.newRows, finalRows);
  return 1;
}
