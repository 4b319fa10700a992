// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkIMUPointsFromTable
 * @brief   Positions of tracked points at the requested time, as vtkPolyData.
 *
 * Input: a table following the project's data contract (see
 * vtkIMUTableConversion): a `time` column in seconds (finite, non-decreasing)
 * and position arrays named `<name><PointSuffix>` (default suffix `_POS`,
 * 3 components, metres). Arrays with the suffix but not 3 components are
 * skipped with a warning.
 *
 * Output: one point per position array, in column order, placed at the
 * requested time (UPDATE_TIME_STEP; the first sample when none is requested).
 * Between two samples the position is interpolated linearly (binary search in
 * the time column, imu::interpolate); before the first and after the last
 * sample it is clamped to that sample.
 *
 * Point data:
 * - `name` (vtkStringArray): the `<name>` part of the array name;
 * - `valid` (vtkUnsignedCharArray): 1 when the position is a real sample
 *   value, 0 when a sample it depends on has NaN/inf components. An invalid
 *   point is still placed at a finite position so that bounds and rendering
 *   stay sane: the nearest finite sample at or before the requested time
 *   (else the first finite one after it), or the origin when the array has
 *   no finite sample at all. Use `valid` to hide or colour such points.
 *
 * Cells: one vertex per valid point, and one line per entry of `Segments`
 * ("a:b,c:d", names without the suffix) whose two points exist and are valid.
 * Entries naming unknown points, or malformed entries, are reported in one
 * warning (repeated only when the list of problems changes).
 *
 * Time: RequestInformation brings the input up to date and advertises
 * TIME_RANGE = [first, last] of the time column and TIME_STEPS = the time
 * column decimated to at most `MaximumTimeSteps` entries (a long recording's
 * full column would make every pipeline-information update and state file
 * huge; any time inside the range can still be requested). The input table is
 * treated as time-independent: the time request is not passed upstream.
 *
 * The input's field data (sampling frequency, units, metadata) is copied to
 * the output.
 */
#ifndef vtkIMUPointsFromTable_h
#define vtkIMUPointsFromTable_h

#include "IMUCommonModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

#include <string>
#include <vector>

class vtkDataArray;
class vtkTable;

class IMUCOMMON_EXPORT vtkIMUPointsFromTable : public vtkPolyDataAlgorithm
{
public:
  static vtkIMUPointsFromTable* New();
  vtkTypeMacro(vtkIMUPointsFromTable, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * Line segments to draw, as comma-separated pairs of point names joined by
   * a colon, e.g. "hip_left:knee_left,knee_left:ankle_left". Names are the
   * array names without PointSuffix; spaces around names are ignored.
   * Default: empty (no lines).
   */
  vtkSetStdStringFromCharMacro(Segments);
  vtkGetCharFromStdStringMacro(Segments);
  ///@}

  ///@{
  /**
   * Suffix that marks position arrays (3 components). Default "_POS".
   */
  vtkSetStdStringFromCharMacro(PointSuffix);
  vtkGetCharFromStdStringMacro(PointSuffix);
  ///@}

  ///@{
  /**
   * Upper bound on the number of advertised TIME_STEPS (the time column is
   * decimated evenly, keeping first and last). 0 advertises only TIME_RANGE.
   * Default 3000.
   */
  vtkSetClampMacro(MaximumTimeSteps, int, 0, VTK_INT_MAX);
  vtkGetMacro(MaximumTimeSteps, int);
  ///@}

protected:
  vtkIMUPointsFromTable();
  ~vtkIMUPointsFromTable() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;
  int RequestUpdateExtent(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  std::string Segments;
  std::string PointSuffix = "_POS";
  int MaximumTimeSteps = 3000;

private:
  vtkIMUPointsFromTable(const vtkIMUPointsFromTable&) = delete;
  void operator=(const vtkIMUPointsFromTable&) = delete;

  /// Refreshes TimeCache from the table's time column when that changed;
  /// returns an error message (empty on success).
  std::string UpdateTimeCache(vtkTable* table);
  /// Warns with `message` unless it equals the last one given (warn once).
  void WarnOnce(const std::string& message, std::string& last);

  std::vector<double> TimeCache;
  vtkDataArray* TimeCacheArray = nullptr; // not owned; identity check only
  vtkMTimeType TimeCacheMTime = 0;
  std::string LastSegmentWarning;
  std::string LastArrayWarning;
};

#endif
