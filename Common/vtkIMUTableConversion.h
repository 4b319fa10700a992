// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkIMUTableConversion
 * @brief   Maps the project's data contract between imu::SignalTable and vtkTable.
 *
 * The vtkTable form of the contract (documented in the README):
 * - a column `time` (1 component, seconds);
 * - one vtkDoubleArray per signal, named `<point>_<TYPE>`, with component names
 *   (`x,y,z` or `w,x,y,z` for ORNT quaternions);
 * - field data: `SamplingFrequency` (1 double, Hz; NaN when irregular),
 *   `Units` (vtkStringArray, 2 components per tuple: array name, unit),
 *   every metadata entry as a 1-value vtkStringArray named after its key, and
 *   `MissingSamplesChannel` / `MissingSamplesCount` (parallel arrays: channels
 *   that had n/a cells and how many).
 *
 * Static helpers only; the algorithms stay in Core and never see VTK.
 */
#ifndef vtkIMUTableConversion_h
#define vtkIMUTableConversion_h

#include "IMUCommonModule.h" // for export macro
#include "vtkObject.h"

class vtkInformation;
class vtkDoubleArray;

#include <exception> // for ErrorMessage
#include <set>       // for FromVTKBorrowed
#include <string>
#include <vector> // for ToVTK

class vtkTable;
class vtkFieldData;
namespace imu
{
struct SignalTable;
}

class IMUCOMMON_EXPORT vtkIMUTableConversion : public vtkObject
{
public:
  static vtkIMUTableConversion* New();
  vtkTypeMacro(vtkIMUTableConversion, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// Name of the time column of the contract.
  static const char* TimeColumnName() { return "time"; }

  /// Fills `out` (cleared first) from `in`.
  static void ToVTK(const imu::SignalTable& in, vtkTable* out);
  /// The same from a table given up: each signal's values are freed once copied, so the
  /// conversion never holds two copies of the table.
  static void ToVTK(imu::SignalTable&& in, vtkTable* out);

  /**
   * Fills `out` (cleared first) with arrays that hold the values already (a reader that
   * parsed into them): `time` and `columns[k]` for in.signals[k] (whose values are not
   * used), named and given their component names here; the field data from `in`.
   */
  static void ToVTK(const imu::SignalTable& in, vtkDoubleArray* time,
    const std::vector<vtkDoubleArray*>& columns, vtkTable* out);

  /**
   * Fills `out` from `in`. Columns whose name is not `<point>_<TYPE>` (TYPE in
   * upper case) are kept with an empty point and the whole name as type.
   * Returns false and sets `error` when there is no `time` column.
   */
  static bool FromVTK(vtkTable* in, imu::SignalTable& out, std::string& error);
  /// FromVTK of the columns whose TYPE is in `types` only (copies, for an algorithm that
  /// changes them).
  static bool FromVTK(
    vtkTable* in, imu::SignalTable& out, std::string& error, const std::set<std::string>& types);

  /**
   * FromVTK without copying the signals, for an algorithm that only reads them: only the
   * columns whose TYPE is in `types` (every column when empty), a vtkDoubleArray's values
   * lent (imu::Signal::borrowed) instead of copied (other array types are copied). `in`
   * must stay unchanged while `out` is used. The time column is copied.
   */
  static bool FromVTKBorrowed(
    vtkTable* in, imu::SignalTable& out, std::string& error, const std::set<std::string>& types);

  /// Splits "<point>_<TYPE>" into point and TYPE; false if the name has no such suffix.
  static bool SplitName(const std::string& name, std::string& point, std::string& type);

  /// Contract unit of a type ("m/s^2" for ACCEL, ...), empty when not fixed.
  static std::string ContractUnit(const std::string& type);

  /// Sampling frequency from field data (NaN if absent).
  static double GetSamplingFrequency(vtkFieldData* fd);

  /// Adds a one-tuple vtkDoubleArray of n components named `name` to fd
  /// (how the stages report fitted values, e.g. calibration offsets).
  static void AddFieldDoubles(vtkFieldData* fd, const std::string& name, const double* v, int n);

  /// The value of a one-value field-data string array (empty when absent).
  static std::string FieldString(vtkFieldData* fd, const char* name);
  /// The message of a failure as every adapter reports it: an imu::Error
  /// that names its file as it is (file, line, column where known), anything
  /// else (allocation failures and the like) prefixed with `file` unless it
  /// names it already.
  static std::string ErrorMessage(const std::exception& e, const std::string& file);

  /// Sets a one-value string array `name` on fd (replacing one of that name).
  static void SetFieldString(vtkFieldData* fd, const std::string& name, const std::string& value);

  /**
   * True for a live station's table without a session (not streaming yet, or
   * its start failed): no rows, field data LiveStream "1" and no
   * LiveSessionId (imu::stream::isIdleLiveTable). Every stage passes it on
   * unchanged and quietly (PassIdleLiveTable).
   */
  static bool IsIdleLiveTable(vtkTable* table);

  /// Advertises a time column on a port's information: TIME_RANGE = [first, last] and
  /// TIME_STEPS = the times decimated to at most `maxSteps` (imu::decimateTimes; 0: no
  /// steps). `times` holds `n` finite, non-decreasing values (n > 0).
  static void SetTimeInformation(
    vtkInformation* info, const double* times, vtkIdType n, vtkIdType maxSteps);

protected:
  vtkIMUTableConversion() = default;
  ~vtkIMUTableConversion() override = default;

private:
  static bool FromVTKImpl(vtkTable* in, imu::SignalTable& out, std::string& error,
    const std::set<std::string>& types, bool borrow);
  vtkIMUTableConversion(const vtkIMUTableConversion&) = delete;
  void operator=(const vtkIMUTableConversion&) = delete;
};

#endif
