// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkIMUButterworthFilter
 * @brief   Butterworth filtering of selected signal arrays of a contract table.
 *
 * Input and output: a table of the project's data contract (see
 * vtkIMUTableConversion). The selected arrays are filtered component by
 * component with a Butterworth filter designed as second-order sections
 * (imu::butterworthSos, the design of scipy.signal.butter(..., output='sos'));
 * every other column and the field data are passed on unchanged. Filtered
 * arrays come out as vtkDoubleArray with the same name, components and
 * component names.
 *
 * - FilterType: low-pass, high-pass, band-pass, band-stop; cutoffs in Hz
 *   (CutoffFrequency; CutoffFrequency2 is the upper band edge).
 * - Preset: DEFAULT (the properties below apply; their defaults are a
 *   3rd-order 15 Hz causal low-pass on ACCEL and MAGN, the gyroscope left
 *   alone, imu::PrefilterSettings) or THESIS (the thesis's incoming-data filter: 3rd-order 5 Hz
 *   causal low-pass on ACCEL, GYRO and MAGN, imu::thesisPrefilter(); it
 *   overrides FilterType, Order, CutoffFrequency, Mode, Types and
 *   SelectedArrays). Low-passing the gyroscope removes angular rate that
 *   human motion has (see imu::PrefilterSettings and the README): on the
 *   real qmt walking recording the thesis preset in front of fusion bends the
 *   knee angles by tens of degrees.
 * - Order: the design order N (1..8), default 3.
 * - Mode Causal: one forward pass (scipy's sosfilt), the live-friendly mode;
 *   InitialState chooses a zero start (sosfilt(sos, x)) or the steady state of
 *   the first sample (sosfilt(sos, x, zi=sosfilt_zi(sos) * x[0]), default:
 *   no start-up transient from 0 to e.g. gravity).
 *   Mode ZeroPhase: scipy's sosfiltfilt with default padding (odd extension of
 *   3 * (2 * sections + 1 - min(#b2 == 0, #a2 == 0)) samples at each end). The
 *   design order is applied forward and backward: effective order 2N, zero
 *   phase, |H|^2 = 1/2 (-6 dB) at the cutoff. The thesis's "4th-order
 *   zero-lag, 1 Hz" post-processing filter is Order 2 in ZeroPhase mode
 *   (biomechanics convention: 2nd order run twice = 4th order).
 * - Arrays: SelectedArrays when not empty, else every numeric array whose
 *   name ends in `_<TYPE>` with TYPE in Types (default "ACCEL MAGN").
 *   The `time` column is never filtered.
 * - Sampling rate: SamplingFrequency when > 0, else the field-data
 *   `SamplingFrequency`, else estimated from a uniform `time` column (error if
 *   irregular). A cutoff <= 0 or >= half of it is an error naming the rate.
 * - Gaps: non-finite samples split a channel into runs that are filtered one by
 *   one (gaps stay as they were). In zero-phase mode a run not longer than the
 *   padding is filtered with padlen = run length - 1 ("short" runs).
 *
 * Output field data (besides the input's): `ButterworthFilter` (string: what
 * was done), `ButterworthSOS` (the sections, 6 components b0 b1 b2 a0 a1 a2,
 * one tuple per section) and per filtered array `FilterGaps_<array>`
 * (vtkIdTypeArray, components runs / gap_samples / short_runs, one tuple per
 * array component). Progress is reported per channel.
 *
 * Live stream (field-data string `LiveStream` = "1", the live table contract
 * with LiveSessionId, LiveFirstSample, LiveSessionSamples): the table is a
 * window of the session that moves forward. The filter is then always causal
 * (ZeroPhase needs the whole recording: a warning once per session, and the
 * causal filter is used) and incremental: the second-order-section state of
 * every channel is kept between updates (keyed by the session and the
 * channel), only the rows whose session sample index is beyond the last one
 * processed are filtered, and the rows processed before are copied from the
 * previous output (the cache, which holds one window). Every output row thus
 * equals filtering the whole session at once causally. The state restarts
 * from row 0 of the window (a reset) on a new LiveSessionId, changed
 * parameters or set of filtered arrays, a window that moved backwards, a gap
 * (samples that left the window unprocessed) or an input whose last processed
 * time stamp changed (imu::stream::IncrementalTracker). Rows at or after the
 * input's `LiveFinalSamples` (an upstream stage has not computed them yet) are
 * NaN and filtered with a later update; the output's LiveFinalSamples passes
 * the bound on. Live outputs carry the
 * field-data string `LiveProcessedSamples` (rows filtered in this update) and
 * FilterGaps_<array> counts over the session since the last reset (short_runs
 * is 0). Malformed live fields are an error naming the field; a table
 * flagged LiveStream without any of the three window fields has no place in a
 * session and is filtered as a whole, as a recorded one.
 *
 * Memory and threads: a new array per filtered signal; every other column is the
 * input's (shallow). Gap-free arrays are filtered straight from the input into the
 * output; an array with gaps takes one channel's buffer while it is filtered. The arrays
 * are filtered side by side on every core (vtkIMUSensorLoop), the same bits as one after
 * another.
 */
#ifndef vtkIMUButterworthFilter_h
#define vtkIMUButterworthFilter_h

#include "IMUFiltersModule.h" // for export macro
#include "vtkTableAlgorithm.h"

#include <string>
#include <vector>

class vtkFieldData;

class IMUFILTERS_EXPORT vtkIMUButterworthFilter : public vtkTableAlgorithm
{
public:
  static vtkIMUButterworthFilter* New();
  vtkTypeMacro(vtkIMUButterworthFilter, vtkTableAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum FilterTypes
  {
    LOW_PASS = 0,
    HIGH_PASS = 1,
    BAND_PASS = 2,
    BAND_STOP = 3
  };
  enum Modes
  {
    CAUSAL = 0,
    ZERO_PHASE = 1
  };
  enum InitialStates
  {
    ZERO_STATE = 0,
    STEADY_STATE = 1
  };
  enum Presets
  {
    PRESET_DEFAULT = 0, ///< the properties apply
    PRESET_THESIS = 1   ///< 3rd-order 5 Hz causal low-pass on ACCEL, GYRO, MAGN
  };

  ///@{
  /**
   * PRESET_DEFAULT (default): the filter the properties describe.
   * PRESET_THESIS: the thesis's incoming-data filter, 3rd-order 5 Hz causal
   * low-pass on ACCEL, GYRO and MAGN (imu::thesisPrefilter()), whatever
   * FilterType, Order, CutoffFrequency(2), Mode, Types and SelectedArrays say;
   * InitialState and SamplingFrequency still apply.
   */
  vtkSetClampMacro(Preset, int, PRESET_DEFAULT, PRESET_THESIS);
  vtkGetMacro(Preset, int);
  ///@}

  ///@{
  /**
   * LOW_PASS (default), HIGH_PASS, BAND_PASS or BAND_STOP.
   */
  vtkSetClampMacro(FilterType, int, LOW_PASS, BAND_STOP);
  vtkGetMacro(FilterType, int);
  ///@}

  ///@{
  /**
   * Design order N, 1..8 (default 3). In ZeroPhase mode the effective order
   * is 2N (applied forward and backward).
   */
  vtkSetClampMacro(Order, int, 1, 8);
  vtkGetMacro(Order, int);
  ///@}

  ///@{
  /**
   * Cutoff frequency in Hz (-3 dB point of one pass); the lower band edge for
   * band-pass / band-stop. Default 15 Hz (above the content of segment
   * motion; the thesis's 5 Hz is PRESET_THESIS).  At a sampling rate of
   * 30 Hz or less it must be lowered (the cutoff must lie below Nyquist).
   */
  vtkSetMacro(CutoffFrequency, double);
  vtkGetMacro(CutoffFrequency, double);
  ///@}

  ///@{
  /**
   * Upper band edge in Hz for band-pass / band-stop (ignored otherwise).
   * Default 20 Hz.
   */
  vtkSetMacro(CutoffFrequency2, double);
  vtkGetMacro(CutoffFrequency2, double);
  ///@}

  ///@{
  /**
   * CAUSAL (default, one pass) or ZERO_PHASE (forward-backward, padded).
   */
  vtkSetClampMacro(Mode, int, CAUSAL, ZERO_PHASE);
  vtkGetMacro(Mode, int);
  ///@}

  ///@{
  /**
   * How a causal pass (and each run after a gap) starts: ZERO_STATE or
   * STEADY_STATE (default; the steady state for the run's first sample).
   * Zero-phase mode always uses scipy's sosfiltfilt initial conditions.
   */
  vtkSetClampMacro(InitialState, int, ZERO_STATE, STEADY_STATE);
  vtkGetMacro(InitialState, int);
  ///@}

  ///@{
  /**
   * Signal types to filter when SelectedArrays is empty, separated by spaces
   * or commas. Default "ACCEL MAGN": the gyroscope is not low-passed (the
   * thesis's "ACCEL GYRO MAGN" is the PRESET_THESIS).
   */
  vtkSetStdStringFromCharMacro(Types);
  vtkGetCharFromStdStringMacro(Types);
  ///@}

  ///@{
  /**
   * Explicit list of arrays to filter; when not empty it replaces Types.
   */
  void AddSelectedArray(const char* name);
  void ClearSelectedArrays();
  int GetNumberOfSelectedArrays() const { return static_cast<int>(this->SelectedArrays.size()); }
  const char* GetSelectedArray(int i) const;
  ///@}

  ///@{
  /**
   * Sampling frequency in Hz; 0 (default) takes the field-data
   * `SamplingFrequency`, else a uniform time column.
   */
  vtkSetClampMacro(SamplingFrequency, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(SamplingFrequency, double);
  ///@}

protected:
  vtkIMUButterworthFilter();
  ~vtkIMUButterworthFilter() override;

  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  int Preset = PRESET_DEFAULT;
  int FilterType = LOW_PASS;
  int Order = 3;
  double CutoffFrequency = 15.0;
  double CutoffFrequency2 = 20.0;
  int Mode = CAUSAL;
  int InitialState = STEADY_STATE;
  std::string Types = "ACCEL MAGN";
  std::vector<std::string> SelectedArrays;
  double SamplingFrequency = 0.0;

private:
  vtkIMUButterworthFilter(const vtkIMUButterworthFilter&) = delete;
  /// The filter in effect: the properties, or the preset's values.
  struct Design
  {
    int FilterType;
    int Order;
    double CutoffFrequency;
    double CutoffFrequency2;
    int Mode;
    std::string Types;
    std::vector<std::string> SelectedArrays;
  };
  Design ActiveDesign() const;
  /// The live (incremental) path of RequestData; the state is in Internals.
  /// "LowPass Butterworth, order 2, cutoff 6 Hz": the design, for the field-data report.
  std::string DesignText(const Design& design) const;
  int RequestLive(vtkTable* input, vtkTable* output, vtkFieldData* fieldData, double fs,
    const std::string& rateSource, const std::vector<std::string>& names, const Design& design);
  struct vtkInternals;
  vtkInternals* Internals;
  void operator=(const vtkIMUButterworthFilter&) = delete;
};

#endif
